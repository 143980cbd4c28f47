"""The controller, defined once on the Python side: the tree compiled to a program (program), its CTRNNs
(ctrnn) and preprogrammed behaviours (preprogrammed), the fixed-point formats, quantisation and the integer
step the robot's runtime computes (fixed, fixed_nb), and the robot's raw readings to network inputs
(robot_io).  The simulator and the robot code use it; the C generator (hevo.codegen) only emits from it."""
