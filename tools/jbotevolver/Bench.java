import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.List;
import java.util.Random;

import evolutionaryrobotics.JBotEvolver;

/* hevo's speed benchmark on JBotEvolver's side (tools/bench_sim.py --jbot drives it): every genome of a file (one
 * per line) on `samples` samples of a configuration file, one simulator per sample as JBotEvolver's evolution
 * builds them (taskexecutor.tasks.GenerationalTask: the configuration parsed once), on one thread.  A first pass
 * over the genomes warms the JVM; the second is timed.  Prints the robot steps simulated and the seconds. */
public class Bench {
    static long run(JBotEvolver jbot, List<double[]> genomes, int samples) {
        long steps = 0;
        for (double[] genes : genomes)
            for (int s = 0; s < samples; s++)
                steps += Sample.run(jbot, genes, s % 4, new Random(s)).steps;
        return steps;
    }

    public static void main(String[] args) throws Exception {
        List<double[]> genomes = new ArrayList<double[]>();
        for (String line : Files.readAllLines(Paths.get(args[1])))
            if (!line.trim().isEmpty())
                genomes.add(Sample.genes(line));
        int samples = Integer.parseInt(args[2]);
        JBotEvolver jbot = new JBotEvolver(new String[] { args[0] });
        run(jbot, genomes, samples);
        long t0 = System.nanoTime();
        long steps = run(jbot, genomes, samples);
        double seconds = (System.nanoTime() - t0) / 1e9;
        System.out.println("steps " + steps + " seconds " + seconds);
    }
}
