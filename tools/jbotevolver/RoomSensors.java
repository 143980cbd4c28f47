import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.List;
import java.util.Random;

import evolutionaryrobotics.JBotEvolver;
import mathutils.Vector2d;
import simulation.Simulator;
import simulation.environment.TwoRoomsEnvironment;
import simulation.physicalobjects.PhysicalObject;
import simulation.physicalobjects.Prey;
import simulation.physicalobjects.Wall;
import simulation.robot.Robot;
import simulation.robot.sensors.ConeTypeSensor;
import simulation.robot.sensors.PreySensor;
import simulation.robot.sensors.WallButtonSensor;

/* hevo's side-by-side runner for JBotEvolver d9539d0's two-rooms sensors (tools/jbot_compare.py `rooms` drives
 * it): a configuration file with a PreySensor and a WallButtonSensor in TwoRoomsEnvironment, and a file of lines
 * "prey X Y" (the dust spots, placed in order) and "pose X Y HEADING" (where the robot is put, one after another).
 * Prints "button X Y" for each wall button, "wall X Y WIDTH HEIGHT DOOR" for every wall (its centre and sides,
 * DOOR 1 for the two doors, buttons included as walls), then per pose the readings the sensors computed there ("now", 8 dust
 * and 2 button values) and the values the network reads through the lag buffer ("read", the same order). */
public class RoomSensors {
    public static void main(String[] args) throws Exception {
        JBotEvolver jbot = new JBotEvolver(new String[] { args[0] });
        Simulator sim = jbot.createSimulator(new Random(1));
        ArrayList<Robot> robots = jbot.createRobots(sim);
        sim.addRobots(robots);
        sim.setupEnvironment();
        TwoRoomsEnvironment env = (TwoRoomsEnvironment) sim.getEnvironment();
        Robot robot = robots.get(0);
        PreySensor dust = (PreySensor) robot.getSensorByType(PreySensor.class);
        WallButtonSensor button = (WallButtonSensor) robot.getSensorByType(WallButtonSensor.class);
        java.lang.reflect.Field now = ConeTypeSensor.class.getDeclaredField("readings");
        now.setAccessible(true);

        List<String> lines = Files.readAllLines(Paths.get(args[1]));
        ArrayList<Prey> preys = new ArrayList<Prey>();
        for (PhysicalObject o : env.getAllObjects())
            if (o instanceof Prey)
                preys.add((Prey) o);
        int p = 0;
        for (String line : lines) {
            String[] f = line.trim().split("\\s+");
            if (f[0].equals("prey"))
                preys.get(p++).teleportTo(new Vector2d(Double.parseDouble(f[1]), Double.parseDouble(f[2])));
        }
        for (Wall w : env.getButtons())
            System.out.println(String.format("button %.9f %.9f", w.getPosition().getX(), w.getPosition().getY()));
        java.lang.reflect.Field doorsField = TwoRoomsEnvironment.class.getDeclaredField("doors");
        doorsField.setAccessible(true);
        List<?> doors = (List<?>) doorsField.get(env);
        for (PhysicalObject o : env.getAllObjects())
            if (o instanceof Wall) {
                Wall w = (Wall) o;
                System.out.println(String.format("wall %.9f %.9f %.9f %.9f %d", w.getPosition().getX(),
                        w.getPosition().getY(), w.getWidth(), w.getHeight(), doors.contains(w) ? 1 : 0));
            }
        ArrayList<PhysicalObject> all = env.getAllObjects();
        int t = 0;
        for (String line : lines) {
            String[] f = line.trim().split("\\s+");
            if (!f[0].equals("pose"))
                continue;
            robot.teleportTo(new Vector2d(Double.parseDouble(f[1]), Double.parseDouble(f[2])));
            robot.setOrientation(Double.parseDouble(f[3]));
            // every object as if teleported: ClosePhysicalObjects looks at all of them, however far the robot jumped
            robot.updateSensors(t++, all);
            StringBuilder out = new StringBuilder("now");
            for (ConeTypeSensor s : new ConeTypeSensor[] { dust, button })
                for (double v : (double[]) now.get(s))
                    out.append(String.format(" %.9f", v));
            out.append("\nread");
            for (ConeTypeSensor s : new ConeTypeSensor[] { dust, button })
                for (int i = 0; i < s.getNumberOfSensors(); i++)
                    out.append(String.format(" %.9f", s.getSensorReading(i)));
            System.out.println(out);
        }
    }
}
