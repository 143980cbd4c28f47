import java.util.ArrayList;
import java.util.Random;

import evolutionaryrobotics.JBotEvolver;
import evolutionaryrobotics.evaluationfunctions.EvaluationFunction;
import evolutionaryrobotics.neuralnetworks.Chromosome;
import simulation.Simulator;
import simulation.robot.Robot;

/* One sample of a configuration as JBotEvolver's evolution and post-evaluation run it (GenerationalTask,
 * PostEvaluationTask): a simulator on `random`, the environment's fitness sample, the robots carrying the
 * genome, the evaluation function watching.  Shared by hevo's runners (Bench, PostEval). */
public class Sample {
    public final double fitness;
    public final long steps;

    Sample(double fitness, long steps) {
        this.fitness = fitness;
        this.steps = steps;
    }

    public static Sample run(JBotEvolver jbot, double[] genes, int fitnesssample, Random random) {
        Simulator sim = jbot.createSimulator(random);
        jbot.getArguments().get("--environment").setArgument("fitnesssample", fitnesssample);
        ArrayList<Robot> robots = jbot.createRobots(sim);
        jbot.setChromosome(robots, new Chromosome(genes, 0));
        sim.addRobots(robots);
        EvaluationFunction eval = EvaluationFunction.getEvaluationFunction(jbot.getArguments().get("--evaluation"));
        sim.addCallback(eval);
        sim.simulate();
        return new Sample(eval.getFitness(), sim.getTime().longValue());
    }

    /* A genome written as comma-separated numbers. */
    public static double[] genes(String text) {
        String[] parts = text.trim().split(",");
        double[] genes = new double[parts.length];
        for (int i = 0; i < parts.length; i++)
            genes[i] = Double.parseDouble(parts[i].trim());
        return genes;
    }
}
