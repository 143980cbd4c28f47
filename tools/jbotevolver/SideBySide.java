import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Random;

import evolutionaryrobotics.JBotEvolver;
import evolutionaryrobotics.evaluationfunctions.EvaluationFunction;
import evolutionaryrobotics.neuralnetworks.Chromosome;
import simulation.Simulator;
import simulation.Updatable;
import simulation.robot.DifferentialDriveRobot;
import simulation.robot.Robot;
import simulation.robot.sensors.EpuckIRSensor;
import simulation.robot.sensors.EpuckLightSensor;

/* hevo's side-by-side runner for JBotEvolver d9539d0 (tools/jbot_compare.py drives it): one sample of a
 * configuration file with one genome.  Prints the IR reference rows the sensors drew, the start pose, then per
 * control step: step, x, y, heading, the four IR readings, the two light readings (0 without light sensors), the two
 * wheel speeds, collided (0/1), fitness. */
public class SideBySide {
    public static void main(String[] args) throws Exception {
        double[] genes = Sample.genes(new String(Files.readAllBytes(Paths.get(args[2]))));
        JBotEvolver jbot = new JBotEvolver(new String[] { args[0] });
        jbot.getArguments().get("--environment").setArgument("fitnesssample", Integer.parseInt(args[1]));
        Simulator sim = jbot.createSimulator(new Random(1));
        ArrayList<Robot> robots = jbot.createRobots(sim);
        jbot.setChromosome(robots, new Chromosome(genes, 0));
        sim.addRobots(robots);
        final EvaluationFunction eval = EvaluationFunction.getEvaluationFunction(jbot.getArguments().get("--evaluation"));
        sim.addCallback(eval);
        final DifferentialDriveRobot robot = (DifferentialDriveRobot) robots.get(0);
        final EpuckIRSensor ir = (EpuckIRSensor) robot.getSensorByType(EpuckIRSensor.class);
        sim.setupEnvironment();
        java.lang.reflect.Field refs = EpuckIRSensor.class.getDeclaredField("chosenReferences");
        refs.setAccessible(true);
        int[] rows = (int[]) refs.get(ir);
        System.out.println("rows " + rows[0] + " " + rows[1] + " " + rows[2] + " " + rows[3]);
        final EpuckLightSensor light = (EpuckLightSensor) robot.getSensorByType(EpuckLightSensor.class);
        if (light != null) {
            java.lang.reflect.Field lrefs = EpuckLightSensor.class.getDeclaredField("chosenReferences");
            lrefs.setAccessible(true);
            int[] lrows = (int[]) lrefs.get(light);
            System.out.println("lightrows " + lrows[0] + " " + lrows[1]);
        } else {
            System.out.println("lightrows -1 -1");
        }
        System.out.println(String.format("start %.6f %.6f %.6f", robot.getPosition().getX(), robot.getPosition().getY(),
                robot.getOrientation()));
        sim.addCallback(new Updatable() {
            public void update(Simulator s) {
                StringBuilder line = new StringBuilder(String.format("%d %.6f %.6f %.6f", s.getTime().intValue(),
                        robot.getPosition().getX(), robot.getPosition().getY(), robot.getOrientation()));
                for (int i = 0; i < 4; i++)
                    line.append(String.format(" %.6f", ir.getSensorReading(i)));
                for (int i = 0; i < 2; i++)
                    line.append(String.format(" %.6f", light == null ? 0.0 : light.getSensorReading(i)));
                line.append(String.format(" %.6f %.6f %d %.6f", robot.getLeftWheelSpeed(), robot.getRightWheelSpeed(),
                        robot.isInvolvedInCollison() ? 1 : 0, eval.getFitness()));
                System.out.println(line);
            }
        });
        sim.simulate();
    }
}
