"""ctfit.batch: a manifest's captures fitted in this process or as tasks on a Dask cluster.

Both run the library's batch steps (app/batch.h): each capture into OUT_DIR/NAME.json,
skipped where up to date, its failure recorded; OUT_DIR/summary.jsonl and summary.csv.
"""

import json
import os

from . import _ctfit


def _run_entry(manifest, index, out_dir, resume):
    # On a worker: one capture on one thread (the cluster's cores are shared out
    # by running tasks side by side).
    return _ctfit.run_batch_entry(manifest, index, out_dir, resume, 1)


def batch(manifest, out_dir, client=None, jobs=0, resume=True):
    """Fits every capture of `manifest` (JSON Lines or CSV, as ``ctfit batch`` takes)
    into `out_dir`; returns the outcomes (summary.jsonl's rows) as dicts.

    client: None runs here, `jobs` captures at a time (0: one per core); a
        dask.distributed.Client, or a scheduler address ("tcp://host:8786"), runs
        one task per capture on that cluster. Workers must import ctfit and see
        the manifest's files and out_dir at the same paths (a shared filesystem).
    """
    manifest = os.path.abspath(os.fspath(manifest))
    out_dir = os.path.abspath(os.fspath(out_dir))
    if client is None:
        rows = _ctfit.run_batch(manifest, out_dir, int(jobs), bool(resume))
        return [json.loads(r) for r in rows]
    if isinstance(client, str):
        from dask.distributed import Client

        client = Client(client)
    count = _ctfit.manifest_size(manifest)
    os.makedirs(out_dir, exist_ok=True)
    futures = client.map(
        _run_entry,
        [manifest] * count,
        range(count),
        out_dir=out_dir,
        resume=bool(resume),
        pure=False,
    )
    rows = client.gather(futures)
    _ctfit.write_batch_summary(out_dir, rows)
    return [json.loads(r) for r in rows]
