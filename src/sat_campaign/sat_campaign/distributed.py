"""Campaign execution: chunks of runs on Dask (dask.distributed), a progress bar, and a results
table appended per finished chunk so that a campaign stopped at any point resumes without
redoing finished runs.

- `workers=0`: serial, in this process (no Dask; tests, debugging).
- default: a `LocalCluster` of `workers` single-threaded worker processes on this machine;
  `scheduler="tcp://host:port"`: the same chunks on an existing (remote) Dask cluster, whose
  workers must be able to import sat_campaign (the project packages installed, or PYTHONPATH).
- The table `<out>/runs.csv` (one row per run, floats written with repr so they read back
  bit-exact) is appended and fsync'ed after each chunk; `<out>/campaign.json` records the
  campaign's configuration, and a resume with a different configuration is refused. On resume a
  torn last line (a kill during the write) is dropped and that chunk's runs are redone.
- Each run's result depends only on its spec (seeded per run), so the split into chunks and
  workers does not change any result.
"""
import csv
import io
import json
import logging
import os
import sys
import time

from .models import run_chunk

STR_COLS = ("run_id", "kind", "factor")
INT_COLS = ("sign", "seed", "n_window", "run_steps")
BASE_COLS = ("run_id", "kind", "factor", "sign", "seed")


class CampaignError(Exception):
    """A campaign cannot run or resume (e.g. a results table of another configuration); str()
    is one line."""


def table_columns(model):
    """Columns of a model's results table: run_id, kind, factor, sign, seed, then the model's.

    Parameters
    ----------
    model : object
        A campaign model (sat_campaign.models) with ``columns()``.

    Returns
    -------
    list of str
        Column names.
    """
    return list(BASE_COLS) + list(model.columns())


def _fmt(v):
    return repr(float(v)) if isinstance(v, float) else str(v)


def _parse(col, s):
    if col in STR_COLS:
        return s
    if col in INT_COLS:
        if col == "sign" and not s.lstrip("+-").isdigit():
            return float(s)          # a sweep's multiple of the bound (sensitivity.sweep_specs)
        return int(s)
    return float(s)


def read_rows(path, columns):
    """Finished rows of a results table; rewrites the file without a torn last line.

    Parameters
    ----------
    path : str
        The CSV table (absent: no rows).
    columns : list of str
        Expected header (CampaignError otherwise).

    Returns
    -------
    list of dict
        {column: value} per row (floats bit-exact, ints and strings typed by column).
    """
    if not os.path.exists(path):
        return []
    with open(path, encoding="utf-8", newline="") as f:
        text = f.read()
    lines = text.split("\n")
    complete = lines[:-1]            # the part after the last newline is torn (or empty)
    if not complete:
        return []
    header = next(csv.reader([complete[0]]))
    if header != list(columns):
        raise CampaignError(f"{path}: its columns differ from this campaign's (use another --out or --fresh)")
    rows = []
    for line in complete[1:]:
        if not line:
            continue
        vals = next(csv.reader([line]))
        if len(vals) != len(columns):
            break
        try:
            rows.append({c: _parse(c, v) for c, v in zip(columns, vals)})
        except ValueError:
            break
    if text and (not text.endswith("\n") or len(rows) != len([x for x in complete[1:] if x])):
        _write(path, columns, rows, mode="w")
    return rows


def _write(path, columns, rows, mode="a"):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if mode == "w" or not os.path.exists(path) or os.path.getsize(path) == 0:
        w.writerow(columns)
    for r in rows:
        w.writerow([_fmt(r[c]) for c in columns])
    tmp = path + ".tmp" if mode == "w" else None
    with open(tmp or path, "w" if mode == "w" else "a", encoding="utf-8", newline="") as f:
        f.write(buf.getvalue())
        f.flush()
        os.fsync(f.fileno())
    if tmp:
        os.replace(tmp, path)


def append_rows(path, columns, rows):
    """Append rows to a results table (header first when the file is new), fsync'ed.

    Parameters
    ----------
    path : str
        The CSV table.
    columns : list of str
        Column names.
    rows : iterable of dict
        {column: value} per row.
    """
    _write(path, columns, rows, mode="a")


def _check_manifest(out_dir, model, fresh):
    path = os.path.join(out_dir, "campaign.json")
    cfg = json.loads(json.dumps(model.config(), default=str))
    if os.path.exists(path) and not fresh:
        with open(path, encoding="utf-8") as f:
            old = json.load(f)
        if old != cfg:
            raise CampaignError(f"{out_dir} holds results of a different campaign configuration "
                                "(use another --out, or --fresh to discard them)")
    else:
        with open(path, "w", encoding="utf-8") as f:
            json.dump(cfg, f, indent=1)


def _client(workers, scheduler):
    from dask.distributed import Client, LocalCluster
    if scheduler:
        try:
            return Client(scheduler, timeout="5s"), None
        except (OSError, TimeoutError) as e:
            raise CampaignError(f"cannot connect to the Dask scheduler {scheduler}: {e}") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def execute(model, specs, out_dir, table="runs.csv", chunk_size=100, workers=2, scheduler=None,
            progress=True, fresh=False, label="runs"):
    """Run `specs` (those not already in the table), append rows per chunk; returns (rows in
    spec order, info dict: reused, computed, wall_s, run_steps_computed).

    Parameters
    ----------
    model : object
        A campaign model (sat_campaign.models) whose ``run_chunk`` computes the rows.
    specs : list of dict
        Run specs, each with a unique run_id.
    out_dir : str
        Campaign folder (the table and campaign.json).
    table : str, optional
        Table file name.
    chunk_size : int, optional
        Runs per chunk (one table append each).
    workers : int, optional
        Local Dask worker processes (0: serial, in this process).
    scheduler : str, optional
        Address of an existing Dask scheduler ("tcp://host:port").
    progress : bool, optional
        Show a progress bar.
    fresh : bool, optional
        Start over (drop the table and the manifest).
    label : str, optional
        Progress-bar label.

    Returns
    -------
    rows : list of dict
        One row per spec, in spec order.
    info : dict
        reused, computed, wall_s, run_steps_computed (and the rate figures).
    """
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, table)
    cols = table_columns(model)
    if fresh and os.path.exists(path):
        os.remove(path)
    _check_manifest(out_dir, model, fresh)
    done = {r["run_id"]: r for r in read_rows(path, cols)}
    want = {s["run_id"] for s in specs}
    todo = [s for s in specs if s["run_id"] not in done]
    chunks = [todo[i:i + chunk_size] for i in range(0, len(todo), max(1, chunk_size))]
    reused = len([s for s in specs if s["run_id"] in done])
    t0 = time.perf_counter()
    steps = 0
    bar = None
    client = cluster = None
    if chunks and (workers > 0 or scheduler):
        client, cluster = _client(workers, scheduler)
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(specs), initial=reused, unit="run", desc=label, file=sys.stderr,
                   dynamic_ncols=True, smoothing=0.1)

    def take(rows):
        nonlocal steps
        append_rows(path, cols, rows)
        for r in rows:
            done[r["run_id"]] = r
            steps += int(r.get("run_steps", 0))
        if bar is not None:
            bar.update(len(rows))

    try:
        if not chunks:
            pass
        elif workers == 0 and not scheduler:
            for ch in chunks:
                take(run_chunk(model, ch))
        else:
            from dask.distributed import as_completed
            futs = [client.submit(run_chunk, model, ch, pure=False) for ch in chunks]
            for fut in as_completed(futs):
                take(fut.result())
    finally:
        if bar is not None:
            bar.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - t0
    rows = [done[s["run_id"]] for s in specs if s["run_id"] in want]
    return rows, {"reused": reused, "computed": len(todo), "wall_s": wall, "run_steps_computed": steps,
                  "run_steps_per_s": steps / wall if wall > 0 and steps else None}
