import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.ArrayList;
import java.util.Random;

import evolutionaryrobotics.JBotEvolver;
import evolutionaryrobotics.evaluationfunctions.EvaluationFunction;
import evolutionaryrobotics.neuralnetworks.Chromosome;
import simulation.Simulator;
import simulation.robot.Robot;

/* JBotEvolver's post-evaluation of one genome, as its PostEvaluationTask runs it (tools/authors_controllers.py
 * drives it): for each of the configuration file's `configs` environment configurations (fitnesssample), samples
 * 0 to n - 1, sample i seeded with Random(i).  Prints "config sample fitness" per sample. */
public class PostEval {
    public static void main(String[] args) throws Exception {
        String[] text = new String(Files.readAllBytes(Paths.get(args[1]))).trim().split(",");
        double[] genes = new double[text.length];
        for (int i = 0; i < text.length; i++)
            genes[i] = Double.parseDouble(text[i].trim());
        int configs = Integer.parseInt(args[2]);
        int n = Integer.parseInt(args[3]);
        JBotEvolver jbot = new JBotEvolver(new String[] { args[0] });
        for (int c = 0; c < configs; c++) {
            for (int i = 0; i < n; i++) {
                Simulator sim = jbot.createSimulator(new Random(i));
                jbot.getArguments().get("--environment").setArgument("fitnesssample", c);
                ArrayList<Robot> robots = jbot.createRobots(sim);
                jbot.setChromosome(robots, new Chromosome(genes, 0));
                sim.addRobots(robots);
                EvaluationFunction eval = EvaluationFunction.getEvaluationFunction(jbot.getArguments().get("--evaluation"));
                sim.addCallback(eval);
                sim.simulate();
                System.out.println(c + " " + i + " " + eval.getFitness());
            }
        }
    }
}
