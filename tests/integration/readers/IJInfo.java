// Opens a TIFF with ImageJ 1.x's own reader, headless, and prints what ImageJ
// sees: dimensions and spatial calibration. With --save-as OUT it also saves
// the image as ImageJ writes TIFFs, for reading those back.
//
// javac -cp /usr/share/java/ij.jar -d DIR IJInfo.java
// java -Djava.awt.headless=true -cp /usr/share/java/ij.jar:DIR IJInfo FILE [--save-as OUT]
import ij.IJ;
import ij.ImagePlus;
import ij.measure.Calibration;
import java.math.BigDecimal;
import java.math.MathContext;

public class IJInfo {
  // Six significant digits, no trailing zeros: 0.19459999 -> 0.1946.
  static String round(double v) {
    return new BigDecimal(v).round(new MathContext(6)).stripTrailingZeros().toPlainString();
  }

  public static void main(String[] args) {
    if (args.length != 1 && !(args.length == 3 && args[1].equals("--save-as"))) {
      System.err.println("usage: IJInfo FILE [--save-as OUT]");
      System.exit(2);
    }
    ImagePlus imp = IJ.openImage(args[0]);
    if (imp == null) {
      System.err.println("ImageJ could not open " + args[0]);
      System.exit(1);
    }
    int[] d = imp.getDimensions();
    Calibration c = imp.getCalibration();
    System.out.println("dims w=" + d[0] + " h=" + d[1] + " c=" + d[2] + " slices=" + d[3] + " frames=" + d[4]
        + " bitDepth=" + imp.getBitDepth() + " stackSize=" + imp.getStackSize());
    System.out.println("calibration pw=" + round(c.pixelWidth) + " ph=" + round(c.pixelHeight) + " pd="
        + round(c.pixelDepth) + " unit=" + c.getUnit());
    System.out.println("exact pw=" + c.pixelWidth + " ph=" + c.pixelHeight + " pd=" + c.pixelDepth);
    // First pixel of each slice, in ImageJ's stack order, to check the z order.
    StringBuilder first = new StringBuilder("first_pixels");
    for (int i = 1; i <= imp.getStackSize(); ++i)
      first.append(' ').append(imp.getStack().getProcessor(i).get(0, 0));
    System.out.println(first);
    if (args.length == 3 && !IJ.saveAsTiff(imp, args[2])) {
      System.err.println("ImageJ could not save " + args[2]);
      System.exit(1);
    }
  }
}
