// What ImageJ sees of the current image, a TIFF its own reader (no
// Bio-Formats) opened: dimensions, calibration, whether it is a (composite)
// hyperstack, and the pixel at (64, 64) of every channel and slice, in that
// order. Run headless through RunImageJMacro.java (it opens the file, the
// argument):
//   java -Djava.awt.headless=true -cp /usr/share/java/ij.jar:DIR RunImageJMacro imagej_hyperstack.ijm FILE
Stack.getDimensions(width, height, channels, slices, frames);
print("dims " + width + " " + height + " " + channels + " " + slices + " " + frames);
getVoxelSize(pw, ph, pd, unit);
print("voxel " + d2s(pw, 6) + " " + d2s(ph, 6) + " " + d2s(pd, 6) + " " + unit);
print("hyperstack " + Stack.isHyperstack + " composite " + is("composite") + " bits " + bitDepth());
line = "pixels";
for (z = 1; z <= slices; z++) {
  for (c = 1; c <= channels; c++) {
    Stack.setPosition(c, z, 1);
    line = line + " " + getPixel(64, 64);
  }
}
print(line);
