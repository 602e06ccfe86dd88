// Runs an ImageJ macro headless on a file opened by ImageJ's own reader (the
// one File > Open uses, without Bio-Formats). The macro's own open() would
// first build ImageJ's menus, which a headless JVM refuses, so the file is
// opened here and given to the macro as its current image.
//
// javac -cp /usr/share/java/ij.jar -d DIR RunImageJMacro.java
// java -Djava.awt.headless=true -cp /usr/share/java/ij.jar:DIR RunImageJMacro MACRO.ijm FILE
import ij.IJ;
import ij.ImagePlus;
import ij.WindowManager;
import ij.macro.Interpreter;
import java.nio.charset.StandardCharsets;
import java.nio.file.Files;
import java.nio.file.Paths;

public class RunImageJMacro {
  public static void main(String[] args) throws Exception {
    if (args.length != 2) {
      System.err.println("usage: RunImageJMacro MACRO.ijm FILE");
      System.exit(2);
    }
    ImagePlus imp = IJ.openImage(args[1]);
    if (imp == null) {
      System.err.println("ImageJ could not open " + args[1]);
      System.exit(1);
    }
    Interpreter.batchMode = true;
    Interpreter.addBatchModeImage(imp);
    WindowManager.setTempCurrentImage(imp);
    String macro = new String(Files.readAllBytes(Paths.get(args[0])), StandardCharsets.UTF_8);
    new Interpreter().run(macro, args[1]);
  }
}
