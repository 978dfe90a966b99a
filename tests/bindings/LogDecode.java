// Decodes every event of LCM logs through the Sextant message jar: the type is found by the
// payload's 8-byte fingerprint among the classes of sextant_lcmtypes.jar, the payload decoded
// by the generated class and encoded again, and the bytes must be the original payload.
//   java -cp lcm.jar:sextant_lcmtypes.jar:sextant_java_type_tests.jar LogDecode A.lcmlog ...
// Prints one line per channel (channel, type, messages, failures) and a total; exit status 1
// when any event fails (unknown fingerprint, decode error, re-encoding differs), 2 on misuse.
// Run it with a small heap (-Xmx256m): a garbled length field then fails at once instead of
// the JVM collecting garbage before it gives up on a multi-gigabyte array.
import java.io.ByteArrayOutputStream;
import java.io.DataOutputStream;
import java.io.File;
import java.io.IOException;
import java.lang.reflect.Constructor;
import java.util.Arrays;
import java.util.Enumeration;
import java.util.HashMap;
import java.util.Map;
import java.util.TreeMap;
import java.util.jar.JarEntry;
import java.util.jar.JarFile;
import lcm.lcm.LCMEncodable;
import lcm.logging.Log;

public final class LogDecode {
  private static final class Count {
    String type = "?";
    long messages;
    long failures;
  }

  public static void main(String[] args) throws Exception {
    if (args.length < 2 || args[0].equals("--help")) {
      System.out.println("usage: LogDecode <sextant_lcmtypes.jar> <log.lcmlog>...");
      System.exit(args.length > 0 && args[0].equals("--help") ? 0 : 2);
    }
    Map<Long, Class<?>> types = typesByFingerprint(args[0]);
    if (types.isEmpty()) {
      System.err.println("no LCM types in " + args[0]);
      System.exit(2);
    }
    Map<String, Count> counts = new TreeMap<>();
    long total = 0, failures = 0;
    for (int i = 1; i < args.length; ++i) {
      Log log = new Log(args[i], "r");
      while (true) {
        Log.Event ev;
        try {
          ev = log.readNext();
        } catch (java.io.EOFException e) {
          break;
        }
        Count c = counts.computeIfAbsent(ev.channel, k -> new Count());
        ++c.messages;
        ++total;
        String error = check(types, ev.data, c);
        if (error != null) {
          ++c.failures;
          ++failures;
          if (c.failures <= 3) System.err.println(args[i] + " " + ev.channel + " event " + ev.eventNumber + ": " + error);
        }
      }
      log.close();
    }
    for (Map.Entry<String, Count> e : counts.entrySet()) {
      Count c = e.getValue();
      System.out.println(e.getKey() + " " + c.type + " " + c.messages + " " + c.failures);
    }
    System.out.println("total " + total + " failures " + failures);
    System.exit(failures == 0 && total > 0 ? 0 : 1);
  }

  // null when the payload decodes and re-encodes to itself, else what went wrong.
  private static String check(Map<Long, Class<?>> types, byte[] data, Count c) {
    if (data.length < 8) return "payload of " + data.length + " bytes";
    long fp = 0;
    for (int k = 0; k < 8; ++k) fp = (fp << 8) | (data[k] & 0xff);
    Class<?> cls = types.get(fp);
    if (cls == null) return String.format("unknown fingerprint %016x", fp);
    c.type = cls.getName();
    try {
      Constructor<?> ctor = cls.getConstructor(byte[].class);
      LCMEncodable msg = (LCMEncodable) ctor.newInstance((Object) data);
      ByteArrayOutputStream bytes = new ByteArrayOutputStream(data.length);
      msg.encode(new DataOutputStream(bytes));
      if (!Arrays.equals(bytes.toByteArray(), data)) return "re-encoding differs from the payload";
    } catch (ReflectiveOperationException | IOException | RuntimeException e) {
      Throwable cause = e.getCause() != null ? e.getCause() : e;
      return "decode failed: " + cause;
    }
    return null;
  }

  // Every class in the jar with a static LCM_FINGERPRINT.
  private static Map<Long, Class<?>> typesByFingerprint(String jar) throws IOException {
    Map<Long, Class<?>> out = new HashMap<>();
    try (JarFile jf = new JarFile(new File(jar))) {
      for (Enumeration<JarEntry> en = jf.entries(); en.hasMoreElements();) {
        String name = en.nextElement().getName();
        if (!name.endsWith(".class") || name.contains("$")) continue;
        String cn = name.substring(0, name.length() - 6).replace('/', '.');
        try {
          Class<?> cls = Class.forName(cn);
          out.put(cls.getField("LCM_FINGERPRINT").getLong(null), cls);
        } catch (ReflectiveOperationException e) {
          // not a message class
        }
      }
    }
    return out;
  }
}
