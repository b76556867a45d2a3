"""ctfit.batch on a real Dask cluster (a LocalCluster of two worker processes) gives
the same material files and summary as `ctfit batch` run serially."""

import csv
import json
import os
import subprocess
import tempfile
import unittest

import numpy as np

import ctfit

try:
    from dask.distributed import Client, LocalCluster
except ImportError as error:  # scripts/setup installs python3-distributed
    Client = None
    IMPORT_ERROR = error

CAPTURES = [  # (name, light, m)
    ("a", [-0.4, 0.3, 1.0], 0.2),
    ("b", [0.3, 0.2, 1.0], 0.3),
    ("c", [0.0, 0.5, 1.0], 0.4),
    ("d", [0.5, -0.2, 1.0], 0.25),
]


def numbers(value, path=""):
    """Every number in a JSON value with its key path."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from numbers(v, f"{path}.{k}")
    elif isinstance(value, list):
        for k, v in enumerate(value):
            yield from numbers(v, f"{path}[{k}]")
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        yield path, float(value)


@unittest.skipIf(Client is None, "dask.distributed is not installed (scripts/setup installs it)")
class DaskBatch(unittest.TestCase):
    def test_a_local_cluster_gives_the_serial_batchs_outputs(self):
        d = tempfile.mkdtemp(prefix="ctfit_dask_")
        lines = []
        for name, light, m in CAPTURES:
            material = {"schema": "ctfit.material/1",
                        "parameters": {"m": m, "eta": 1.6, "ks": 0.4, "kd": [0.5, 0.35, 0.2]}}
            image = ctfit.render(material, light, size=96, circle=(48, 48, 40))
            path = os.path.join(d, name + ".exr")
            import OpenImageIO as oiio

            out = oiio.ImageOutput.create(path)
            out.open(path, oiio.ImageSpec(96, 96, 3, "float"))
            out.write_image(image)
            out.close()
            lines.append(json.dumps({"images": [name + ".exr"], "lights": light,
                                     "circle": [48, 48, 40], "output": name}))
        lines.append('{"images": ["missing.exr"], "lights": [0, 0, 1], "output": "gone"}')
        manifest = os.path.join(d, "m.jsonl")
        with open(manifest, "w") as f:
            f.write("\n".join(lines) + "\n")
        serial = os.path.join(d, "serial")
        run = subprocess.run([os.environ["CTFIT_BINARY"], "batch", "-q", manifest, "-o", serial,
                              "-j", "2"], capture_output=True, text=True)
        self.assertEqual(run.returncode, 4, run.stderr)  # the missing file
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            rows = ctfit.batch(manifest, os.path.join(d, "dask"), client=client)
        self.assertEqual([r["status"] for r in rows], ["fitted"] * 4 + ["failed"])
        self.assertEqual(rows[4]["exit_code"], 3)
        for name, _, _ in CAPTURES:
            with open(os.path.join(serial, name + ".json")) as f:
                a = dict(numbers(json.load(f)))
            with open(os.path.join(d, "dask", name + ".json")) as f:
                b = dict(numbers(json.load(f)))
            # Wall times differ run to run; every other number must not.
            for timing in [k for k in a if k.startswith(".fit.timing") or k == ".fit.seconds"]:
                a.pop(timing)
                b.pop(timing)
            self.assertEqual(a.keys(), b.keys())
            for key in a:
                self.assertAlmostEqual(a[key], b[key], delta=1e-12 * max(1.0, abs(a[key])),
                                       msg=f"{name}{key}")
        # The same summary, but for the seconds each capture took.
        for part in ("serial", "dask"):
            with open(os.path.join(d, part, "summary.csv")) as f:
                table = list(csv.DictReader(f))
            for row in table:
                row.pop("seconds")
            if part == "serial":
                serial_table = table
        self.assertEqual(table, serial_table)


if __name__ == "__main__":
    unittest.main()
