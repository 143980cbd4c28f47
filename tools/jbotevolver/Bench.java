import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.List;
import java.util.Random;

import evolutionaryrobotics.JBotEvolver;
import evolutionaryrobotics.evaluationfunctions.EvaluationFunction;
import evolutionaryrobotics.neuralnetworks.Chromosome;
import simulation.Simulator;
import simulation.robot.Robot;

/* hevo's speed benchmark on JBotEvolver's side (tools/bench_sim.py --jbot drives it): every genome of a file (one
 * per line) on `samples` samples of a configuration file, one simulator per sample as JBotEvolver's evolution
 * builds them (taskexecutor.tasks.GenerationalTask: the configuration parsed once), on one thread.  A first pass
 * over the genomes warms the JVM; the second is timed.  Prints the robot steps simulated and the seconds. */
public class Bench {
    static long run(JBotEvolver jbot, List<double[]> genomes, int samples) throws Exception {
        long steps = 0;
        for (double[] genes : genomes) {
            for (int s = 0; s < samples; s++) {
                jbot.getArguments().get("--environment").setArgument("fitnesssample", s % 4);
                Simulator sim = jbot.createSimulator(new Random(s));
                ArrayList<Robot> robots = jbot.createRobots(sim);
                jbot.setChromosome(robots, new Chromosome(genes, 0));
                sim.addRobots(robots);
                EvaluationFunction eval = EvaluationFunction.getEvaluationFunction(jbot.getArguments().get("--evaluation"));
                sim.addCallback(eval);
                sim.simulate();
                steps += sim.getTime().longValue();
            }
        }
        return steps;
    }

    public static void main(String[] args) throws Exception {
        List<double[]> genomes = new ArrayList<double[]>();
        for (String line : Files.readAllLines(Paths.get(args[1]))) {
            if (line.trim().isEmpty())
                continue;
            String[] text = line.trim().split(",");
            double[] genes = new double[text.length];
            for (int i = 0; i < text.length; i++)
                genes[i] = Double.parseDouble(text[i].trim());
            genomes.add(genes);
        }
        int samples = Integer.parseInt(args[2]);
        JBotEvolver jbot = new JBotEvolver(new String[] { args[0] });
        run(jbot, genomes, samples);
        long t0 = System.nanoTime();
        long steps = run(jbot, genomes, samples);
        double seconds = (System.nanoTime() - t0) / 1e9;
        System.out.println("steps " + steps + " seconds " + seconds);
    }
}
