#!/bin/sh
# Build JBotEvolver at d9539d0 (the paper's code) with hevo's side-by-side runner, the wheel noise compiled out.
#   tools/jbotevolver/build.sh CHECKOUT OUT    CHECKOUT: a clone of github.com/BioMachinesLab/jbotevolver
# OUT gets the sources (with TwoWheelActuator's NOISESTDEV set to 0, a compile-time constant), the classes and
# mazes/ (the maze files TMazeEnvironment reads from its working directory).  Needs git and a JDK (javac).
set -eu
checkout=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out/classes"
git -C "$checkout" archive d9539d0 JBotSim JBotEvolver | tar -x -C "$out"
sed -i 's/NOISESTDEV = 0.05f/NOISESTDEV = 0.0f/' "$out/JBotSim/src/simulation/robot/actuators/TwoWheelActuator.java"
grep -q 'NOISESTDEV = 0.0f' "$out/JBotSim/src/simulation/robot/actuators/TwoWheelActuator.java"
cp="$(ls "$out"/JBotSim/*.jar "$out"/JBotEvolver/*.jar | tr '\n' ':')"
find "$out/JBotSim/src" "$out/JBotEvolver/src" -name '*.java' > "$out/sources.txt"
javac -nowarn -encoding UTF-8 -d "$out/classes" -cp "$cp" @"$out/sources.txt" "$here/SideBySide.java"
echo "$out/classes:$cp" > "$out/classpath.txt"
cp -r "$here/../../hevo/data/mazes" "$out/mazes"
echo "built $out"
