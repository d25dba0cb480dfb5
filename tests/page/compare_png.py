"""Compares 8-bit PNG images of one camera (Python standard library only). Several checks may
be given in one run, separated by --; each image is read once. An image may be given as
FILE.png@X,Y,W,H: its rectangle of W x H pixels at (X, Y).

  compare_png.py luminance PAGE.png REFERENCE.png MAX
      Relative luminance Y (Rec. 709 weights on the sRGB-decoded values) over the pixels that
      show no emitter: the pixels where REFERENCE (a `dmesh view` image, lights saturated to
      white) is pure white, and their 8 neighbours, are left out. Prints the mean of Y in both,
      and the mean absolute per-pixel difference relative to REFERENCE's mean; fails when that
      exceeds MAX (e.g. 0.03).
  compare_png.py differ A.png B.png MIN
      Fails unless the mean absolute difference of the 8-bit values is at least MIN.
  compare_png.py same A.png B.png MAX
      Fails unless the mean absolute difference of the 8-bit values is at most MAX.
  compare_png.py ratio A.png B.png LO HI
      Fails unless the mean relative luminance of A over that of B, over B's non-emitter pixels
      (as above), is in [LO, HI].
  compare_png.py colours IMAGE.png RRGGBB[,RRGGBB...] COUNT...
      For each list of colours, the pixels that have one of them (each channel within 3 codes):
      fails unless there are at least COUNT, or, for COUNT written max:N, at most N.
"""
import functools
import struct
import sys
import zlib


@functools.lru_cache(maxsize=None)
def read_png(path):
    """(width, height, rows as bytes r g b r g b ...) of an 8-bit RGB or RGBA PNG, or of a
    rectangle of it (FILE.png@X,Y,W,H)."""
    if "@" in path:
        name, box = path.rsplit("@", 1)
        x, y, w, h = (int(v) for v in box.split(","))
        fw, fh, rows = read_png(name)
        if x < 0 or y < 0 or w <= 0 or h <= 0 or x + w > fw or y + h > fh:
            raise SystemExit("%s: the rectangle is not inside the %dx%d image" % (path, fw, fh))
        return w, h, [row[3 * x:3 * (x + w)] for row in rows[y:y + h]]
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(path + ": not a PNG")
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
    w, h, depth, colour, _, _, interlace = ihdr
    if depth != 8 or colour not in (2, 6) or interlace:
        raise SystemExit(path + ": only 8-bit RGB or RGBA, not interlaced")
    ch = 3 if colour == 2 else 4
    raw, stride = zlib.decompress(idat), w * ch
    rows, prev, p = [], bytearray(stride), 0
    for _ in range(h):
        f, line = raw[p], bytearray(raw[p + 1:p + 1 + stride])
        p += 1 + stride
        for x in range(stride):
            a = line[x - ch] if x >= ch else 0
            b = prev[x]
            c = prev[x - ch] if x >= ch else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        if ch == 4:
            rgb = bytearray(w * 3)
            for c in range(3):
                rgb[c::3] = line[c::4]
            rows.append(bytes(rgb))
        else:
            rows.append(bytes(line))
        prev = line
    return w, h, rows


def decode(v):
    v /= 255.0
    return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4


LINEAR = [decode(v) for v in range(256)]
YR = [0.2126 * v for v in LINEAR]
YG = [0.7152 * v for v in LINEAR]
YB = [0.0722 * v for v in LINEAR]


def luminance_row(row):
    return [YR[r] + YG[g] + YB[b] for r, g, b in zip(row[0::3], row[1::3], row[2::3])]


def same_size(a, b, pa, pb):
    if (a[0], a[1]) != (b[0], b[1]):
        raise SystemExit("%s is %dx%d, %s %dx%d" % (pa, a[0], a[1], pb, b[0], b[1]))


def luminance_sums(pa, pb):
    """Over the pixels of B that show no emitter: (count, sum Y(A), sum Y(B), sum |dY|)."""
    a, b = read_png(pa), read_png(pb)
    same_size(a, b, pa, pb)
    w, h = b[0], b[1]
    emitter = set()
    for y, row in enumerate(b[2]):
        x = row.find(b"\xff\xff\xff")
        while x >= 0:
            if x % 3 == 0:
                for yy in range(y - 1, y + 2):
                    for xx in range(x // 3 - 1, x // 3 + 2):
                        emitter.add((yy, xx))
            x = row.find(b"\xff\xff\xff", x + 1)
    n, sa, sb, sd = 0, 0.0, 0.0, 0.0
    for y in range(h):
        ya, yb = luminance_row(a[2][y]), luminance_row(b[2][y])
        for x in range(w):
            if (y, x) in emitter:
                continue
            la, lb = ya[x], yb[x]
            n += 1
            sa += la
            sb += lb
            sd += abs(la - lb)
    if n == 0 or sb == 0:
        raise SystemExit("no lit non-emitter pixel in " + pb)
    return n, w * h, sa, sb, sd


def cmd_luminance(page, ref, limit):
    n, total, sa, sb, sd = luminance_sums(page, ref)
    ma, mb, md = sa / n, sb / n, sd / n
    print("%d of %d pixels (emitters left out): mean Y %.5f page, %.5f reference; "
          "mean relative difference %.4f, mean |dY| / mean Y %.4f (at most %.4f)"
          % (n, total, ma, mb, abs(ma - mb) / mb, md / mb, limit))
    return md / mb <= limit


def cmd_ratio(pa, pb, lo, hi):
    n, _, sa, sb, _ = luminance_sums(pa, pb)
    r = sa / sb
    print("%s / %s: mean Y ratio %.4f over %d pixels (in [%g, %g])" % (pa, pb, r, n, lo, hi))
    return lo <= r <= hi


def mean_difference(pa, pb):
    a, b = read_png(pa), read_png(pb)
    same_size(a, b, pa, pb)
    total = sum(abs(u - v) for ra, rb in zip(a[2], b[2]) for u, v in zip(ra, rb))
    return total / (a[0] * a[1] * 3)


def cmd_differ(pa, pb, least):
    mean = mean_difference(pa, pb)
    print("%s vs %s: mean |difference| %.3f codes (at least %.3f)" % (pa, pb, mean, least))
    return mean >= least


def cmd_same(pa, pb, most):
    mean = mean_difference(pa, pb)
    print("%s vs %s: mean |difference| %.3f codes (at most %.3f)" % (pa, pb, mean, most))
    return mean <= most


def cmd_colours(path, specs):
    w, h, rows = read_png(path)
    ok = True
    for colours, least in zip(specs[0::2], specs[1::2]):
        want = [[int(c[i:i + 2], 16) for i in (0, 2, 4)] for c in colours.split(",")]
        count = sum(1 for row in rows for px in zip(row[0::3], row[1::3], row[2::3])
                    if any(all(abs(p - q) <= 3 for p, q in zip(px, c)) for c in want))
        if least.startswith("max:"):
            print("%s: %d pixels of %s (at most %s)" % (path, count, colours, least[4:]))
            ok = ok and count <= int(least[4:])
        else:
            print("%s: %d pixels of %s (at least %s)" % (path, count, colours, least))
            ok = ok and count >= int(least)
    return ok


def run(argv):
    cmd = argv[1] if len(argv) > 1 else ""
    if cmd == "luminance" and len(argv) == 5:
        return cmd_luminance(argv[2], argv[3], float(argv[4]))
    if cmd == "differ" and len(argv) == 5:
        return cmd_differ(argv[2], argv[3], float(argv[4]))
    if cmd == "same" and len(argv) == 5:
        return cmd_same(argv[2], argv[3], float(argv[4]))
    if cmd == "ratio" and len(argv) == 6:
        return cmd_ratio(argv[2], argv[3], float(argv[4]), float(argv[5]))
    if cmd == "colours" and len(argv) >= 5 and len(argv) % 2 == 1:
        return cmd_colours(argv[2], argv[3:])
    raise SystemExit(__doc__)


def main(argv):
    """Runs every check (several may be given, separated by --); fails if any fails."""
    ok, check = True, []
    for arg in argv[1:] + ["--"]:
        if arg != "--":
            check.append(arg)
            continue
        if check and not run([argv[0]] + check):
            print("FAILED: " + " ".join(check))
            ok = False
        check = []
    return ok


if __name__ == "__main__":
    sys.exit(0 if main(sys.argv) else 1)
