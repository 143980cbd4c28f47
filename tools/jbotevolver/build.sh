#!/bin/sh
# Build JBotEvolver at d9539d0 (the paper's code) with hevo's side-by-side runners, the noise compiled out.
#   tools/jbotevolver/build.sh CHECKOUT OUT [noisy]    CHECKOUT: a clone of github.com/BioMachinesLab/jbotevolver
# `noisy` keeps JBotEvolver's noise as it is (for post-evaluations, tools/authors_controllers.py --jbot-noisy).
# OUT gets the sources (with TwoWheelActuator's and MoveForwardBehavior's NOISESTDEV set to 0, compile-time
# constants, and the light sensor's, the light IR boost's and the dust and button sensors' noise taken out), the
# classes and mazes/ (the maze files TMazeEnvironment reads from its working directory).  Needs git and a JDK.
set -eu
checkout=$1
out=$2
noisy=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out/classes"
git -C "$checkout" archive d9539d0 JBotSim JBotEvolver | tar -x -C "$out"
sensors="$out/JBotSim/src/simulation/robot/sensors"
if [ "$noisy" != noisy ]; then
    sed -i 's/NOISESTDEV = 0.05f/NOISESTDEV = 0.0f/' "$out/JBotSim/src/simulation/robot/actuators/TwoWheelActuator.java"
    # the corridor behaviour's speed, drawn once per sample (hevo leaves the draw out: docs/simulator.md)
    sed -i 's/NOISESTDEV = 0.05f/NOISESTDEV = 0.0f/' "$out/JBotSim/src/simulation/robot/behaviors/MoveForwardBehavior.java"
    # the light sensor's noise and the light's IR boost noise, which no configuration option turns off
    sed -i 's/result = currentDistance + random.nextGaussian()/result = currentDistance + 0 * random.nextGaussian()/' \
        "$sensors/EpuckLightSensor.java"
    sed -i 's/\*(1+0.1\*random.nextGaussian())/*(1+0*0.1*random.nextGaussian())/g' "$sensors/EpuckIRSensor.java"
    # the dust and button sensors' (LightTypeSensor's added, ConeTypeSensor's multiplied); the IR and light sensors
    # override the method that reads them
    sed -i 's/NOISESTDEV = 0.05f/NOISESTDEV = 0.0f/' "$sensors/ConeTypeSensor.java"
    sed -i 's/NOISESTDEV = 0.01;/NOISESTDEV = 0.0;/' "$sensors/LightTypeSensor.java"
    grep -q 'NOISESTDEV = 0.0f' "$out/JBotSim/src/simulation/robot/actuators/TwoWheelActuator.java"
    grep -q 'NOISESTDEV = 0.0f' "$sensors/ConeTypeSensor.java"
    grep -q 'NOISESTDEV = 0.0;' "$sensors/LightTypeSensor.java"
    grep -q 'NOISESTDEV = 0.0f' "$out/JBotSim/src/simulation/robot/behaviors/MoveForwardBehavior.java"
    grep -q '0 \* random.nextGaussian' "$sensors/EpuckLightSensor.java"
    test "$(grep -c '1+0\*0.1\*random' "$sensors/EpuckIRSensor.java")" = 2
fi
cp="$(ls "$out"/JBotSim/*.jar "$out"/JBotEvolver/*.jar | tr '\n' ':')"
find "$out/JBotSim/src" "$out/JBotEvolver/src" -name '*.java' > "$out/sources.txt"
javac -nowarn -encoding UTF-8 -d "$out/classes" -cp "$cp" @"$out/sources.txt" "$here/SideBySide.java" "$here/RoomSensors.java" "$here/Bench.java" "$here/PostEval.java" "$here/Sample.java"
echo "$out/classes:$cp" > "$out/classpath.txt"
cp -r "$here/../../hevo/data/mazes" "$out/mazes"
echo "built $out"
