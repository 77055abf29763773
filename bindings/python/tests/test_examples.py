"""The Python quick-start example runs and prints one JSON line (small mesh)."""
import json
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
QUICKSTART = os.path.join(HERE, "..", "..", "..", "examples", "python", "quickstart.py")


class TestExamples(unittest.TestCase):
    def test_quickstart(self):
        env = dict(os.environ, PYTHONPATH=os.path.join(HERE, ".."))
        out = subprocess.run([sys.executable, QUICKSTART, "--nodes", "300", "--v0", "0.2"], env=env,
                             check=True, capture_output=True, text=True, timeout=120).stdout
        result = json.loads(out.strip().splitlines()[-1])
        self.assertGreater(result["fragments"], 1)  # v0 = 0.2 is far above the transition
        self.assertLess(result["mmax_frac"], 1.0)


if __name__ == "__main__":
    unittest.main()
