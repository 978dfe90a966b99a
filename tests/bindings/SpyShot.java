// lcm-spy itself (lcm.spy.Spy, the class /usr/bin/lcm-spy and sextant-spy start) on an LCM URL,
// with the Sextant message jar on the class path: waits until a channel has arrived and lcm-spy
// has decoded it, opens its viewer (what a double click on the row does) and writes a screenshot
// of the screen (an X server, e.g. Xvfb, is needed).
//   java -cp lcm.jar:sextant_lcmtypes.jar:<this jar> lcm.spy.SpyShot URL CHANNEL out.png
// Prints "channel type received" for every channel lcm-spy lists, then "screenshot W H
// colours C foreground F" (F: fraction of pixels that differ from the most common colour).
// Exit status 0 when CHANNEL was decoded by a Sextant type; 1 otherwise; 2 on misuse.
// In package lcm.spy: it reads lcm-spy's channel list, which is package-private.
package lcm.spy;

import java.awt.Rectangle;
import java.awt.Robot;
import java.awt.Toolkit;
import java.awt.image.BufferedImage;
import java.io.File;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import javax.imageio.ImageIO;
import javax.swing.SwingUtilities;

public final class SpyShot {
  public static void main(String[] args) {
    try {
      run(args);
    } catch (Throwable e) {  // Swing threads would keep the JVM alive
      e.printStackTrace();
      System.exit(1);
    }
  }

  private static void run(String[] args) throws Exception {
    if (args.length != 3) {
      System.out.println("usage: SpyShot <lcm-url> <channel> <out.png>");
      System.exit(2);
    }
    final Spy spy = new Spy(args[0]);
    final String channel = args[1];
    ChannelData cd = null;
    for (int i = 0; i < 300 && cd == null; ++i) {  // up to 30 s
      Thread.sleep(100);
      synchronized (spy) {
        ChannelData c = spy.channelMap.get(channel);
        if (c != null && c.nreceived > 0 && c.cls != null && c.last != null) cd = c;
      }
    }
    if (cd == null) {
      System.out.println("channel " + channel + " not received or not decoded within 30 s");
      System.exit(1);
    }
    final ChannelData target = cd;
    SwingUtilities.invokeAndWait(() -> {
      spy.createViewer(target);
      // Beside lcm-spy's channel list, so the screenshot shows both.
      if (target.viewerFrame != null) target.viewerFrame.setBounds(520, 0, 740, 1000);
    });
    Thread.sleep(3000);  // let the viewer draw a few messages
    List<ChannelData> channels;
    synchronized (spy) {
      channels = new ArrayList<>(spy.channelList);
    }
    for (ChannelData c : channels) {
      System.out.println(c.name + " " + (c.cls == null ? "?" : c.cls.getName()) + " " + c.nreceived);
    }
    Rectangle screen = new Rectangle(Toolkit.getDefaultToolkit().getScreenSize());
    BufferedImage img = new Robot().createScreenCapture(screen);
    ImageIO.write(img, "png", new File(args[2]));
    HashMap<Integer, Integer> hist = new HashMap<>();
    for (int y = 0; y < img.getHeight(); ++y) {
      for (int x = 0; x < img.getWidth(); ++x) hist.merge(img.getRGB(x, y), 1, Integer::sum);
    }
    int most = 0;
    for (int n : hist.values()) most = Math.max(most, n);
    double pixels = (double) img.getWidth() * img.getHeight();
    System.out.printf("screenshot %d %d colours %d foreground %.4f%n", img.getWidth(), img.getHeight(),
                      hist.size(), 1.0 - most / pixels);
    boolean decoded = target.cls.getName().startsWith("sextant.");
    System.exit(decoded ? 0 : 1);
  }
}
