"""Image analysis from Python: synthetic discs and rectangles with known areas."""
import math
import os
import tempfile
import unittest

import shellfrag


def L(v):
    return v.tolist() if hasattr(v, "tolist") else list(v)


def picture(w, h, shapes):
    """White background (255), black where any shape(x, y) is true."""
    return [[0 if any(s(x, y) for s in shapes) else 255 for x in range(w)] for y in range(h)]


class TestImage(unittest.TestCase):
    def setUp(self):
        disc = lambda x, y: (x - 60) ** 2 + (y - 60) ** 2 <= 40 ** 2
        rect = lambda x, y: 120 <= x < 150 and 5 <= y < 15
        speck = lambda x, y: x == 5 and y == 150
        self.img = shellfrag.Image.from_pixels(picture(160, 160, [disc, rect, speck]))

    def test_disc_and_rectangle(self):
        self.assertEqual(self.img.size, (160, 160, 255))
        with shellfrag.Scan(self.img, keep_labels=True) as s:
            sm = s.summary()
            self.assertEqual(sm["fragments"], 2)
            self.assertEqual(sm["dust"], 1)  # the single-pixel speck
            frags = s.fragments()
            rect, disc = frags[0], frags[1]  # raster order of the first pixel
            self.assertEqual(rect["pixels"], 300)
            self.assertAlmostEqual(rect["rg"], math.sqrt((30 ** 2 + 10 ** 2) / 12.0), places=9)
            self.assertAlmostEqual(disc["mass"] / (math.pi * 40 ** 2), 1.0, delta=0.01)
            self.assertAlmostEqual(disc["perimeter"] / (2 * math.pi * 40), 1.0, delta=0.02)
            self.assertAlmostEqual(disc["cx"], 60.0, places=9)
            self.assertEqual(L(s.column("mass")), [300.0, disc["mass"]])
            lab = L(s.labels)
            self.assertEqual(lab[60][60], 2)
            self.assertEqual(lab[10][130], 1)
            self.assertEqual(lab[0][0], 0)
            x, y = s.histogram("mass")
            self.assertEqual(len(L(x)), len(L(y)))
            with tempfile.TemporaryDirectory() as d:
                s.write_csv(os.path.join(d, "f.csv"))
                s.write_labels_png(os.path.join(d, "l.png"))
                self.assertTrue(os.path.getsize(os.path.join(d, "l.png")) > 0)

    def test_roundtrip_files_and_streaming_scan(self):
        with tempfile.TemporaryDirectory() as d:
            pgm, png = os.path.join(d, "a.pgm"), os.path.join(d, "a.png")
            self.img.save_pgm(pgm)
            self.img.save_png(png)
            self.assertEqual(L(shellfrag.Image.load(png).pixels()), L(self.img.pixels()))
            with open(pgm, "rb") as fh:
                self.assertEqual(L(shellfrag.Image.from_bytes(fh.read()).pixels()), L(self.img.pixels()))
            self.assertEqual(shellfrag.Scan.from_file(pgm).summary()["fragments"], 2)
            self.assertIsNone(shellfrag.Scan(self.img).labels)

    def test_errors(self):
        with self.assertRaises(shellfrag.InvalidArgument):
            shellfrag.Image.from_pixels([[300]], maxval=255)
        with self.assertRaises(shellfrag.FormatError):
            shellfrag.Image.from_bytes(b"GIF89a....")
        with self.assertRaises(shellfrag.StateError):
            with tempfile.TemporaryDirectory() as d:
                shellfrag.Scan(self.img).write_labels_png(os.path.join(d, "l.png"))
        with self.assertRaises(shellfrag.InvalidArgument):
            shellfrag.Scan(self.img, connectivity=6)


if __name__ == "__main__":
    unittest.main()
