import java.nio.file.Files;
import java.nio.file.Paths;
import java.util.Random;

import evolutionaryrobotics.JBotEvolver;

/* JBotEvolver's post-evaluation of one genome, as its PostEvaluationTask runs it (tools/authors_controllers.py
 * drives it): for each of the configuration file's `configs` environment configurations (fitnesssample), samples
 * 0 to n - 1, sample i seeded with Random(i).  Prints "config sample fitness" per sample. */
public class PostEval {
    public static void main(String[] args) throws Exception {
        double[] genes = Sample.genes(new String(Files.readAllBytes(Paths.get(args[1]))));
        int configs = Integer.parseInt(args[2]);
        int n = Integer.parseInt(args[3]);
        JBotEvolver jbot = new JBotEvolver(new String[] { args[0] });
        for (int c = 0; c < configs; c++)
            for (int i = 0; i < n; i++)
                System.out.println(c + " " + i + " " + Sample.run(jbot, genes, c, new Random(i)).fitness);
    }
}
