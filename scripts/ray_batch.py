"""`regrade batch` on a Ray cluster: one Ray task per garment x target pair, each calling the
native command for its pair (`regrade batch MANIFEST --out DIR --pair K`), then the same
summary and contact sheet as the plain batch (`--summary-only`).

    python scripts/ray_batch.py MANIFEST.json --out DIR [--address HOST:PORT] [--regrade PATH]

- `--address`: the cluster's head (`ray start --head` prints it; `auto` joins the cluster this
  machine is part of). Without it, Ray starts a local cluster in this process.
- Every node needs the `regrade` binary at the same path (`--regrade`, default the checkout's
  target/release/regrade) and DIR and the manifest's files on a shared file system.
- A pair that fails with an error code (a bad target, say) is recorded in its `pair.json` and
  not retried; a task that died (its process killed, or the Ray worker lost) is retried once.
- Pairs already finished in DIR are not redone (the command's own resume).
- `--kill-first-attempt K` (for tests) kills pair K's first process, to show the retry.

Exit status: 0 when every pair is done, 3 when some failed with an error code, 1 otherwise.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import ray

REPO = Path(__file__).resolve().parent.parent


class PairDied(Exception):
    """The pair's process ended without an exit status of its own (killed by a signal)."""


@ray.remote(num_cpus=1, max_retries=1, retry_exceptions=[PairDied])
def run_pair(regrade, manifest, out, index, kill_first):
    marker = Path(out) / f".attempt-{index}"
    first = not marker.exists()
    marker.write_text("started")
    process = subprocess.Popen([regrade, "batch", manifest, "--out", out, "--pair", str(index), "--jobs", "1", "--quiet"], stderr=subprocess.PIPE, text=True)
    if first and kill_first == index:
        process.send_signal(signal.SIGKILL)
    _, stderr = process.communicate()
    if process.returncode < 0:
        raise PairDied(f"pair {index}: its process was killed by signal {-process.returncode}")
    if process.returncode not in (0, 3):
        raise RuntimeError(f"pair {index}: regrade exited with {process.returncode}: {stderr.strip()}")
    return index, process.returncode, 1 if first else 2


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("manifest")
    parser.add_argument("--out", required=True)
    parser.add_argument("--address", default=None)
    parser.add_argument("--regrade", default=str(REPO / "target" / "release" / "regrade"))
    parser.add_argument("--kill-first-attempt", type=int, default=None)
    args = parser.parse_args()
    manifest, out = str(Path(args.manifest).resolve()), str(Path(args.out).resolve())
    os.makedirs(out, exist_ok=True)
    listed = subprocess.run([args.regrade, "batch", manifest, "--out", out, "--list"], capture_output=True, text=True)
    if listed.returncode != 0:
        print(listed.stderr.strip(), file=sys.stderr)
        return 1 if listed.returncode != 2 else 2
    pairs = json.loads(listed.stdout)
    for marker in Path(out).glob(".attempt-*"):
        marker.unlink()

    if args.address:
        ray.init(address=args.address, log_to_driver=False)
    else:
        ray.init(log_to_driver=False, include_dashboard=False)
    resources = ray.cluster_resources()
    print(f"ray_batch: {len(pairs)} pairs on a cluster of {int(resources.get('CPU', 0))} CPUs ({len(ray.nodes())} nodes)", flush=True)
    tasks = [run_pair.remote(args.regrade, manifest, out, p["index"], args.kill_first_attempt) for p in pairs]
    failed_to_run = []
    pending = list(tasks)
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        try:
            index, status, attempts = ray.get(ready[0])
            retried = " (retried after its first attempt died)" if attempts > 1 else ""
            print(f"ray_batch: {pairs[index]['garment']} -> {pairs[index]['target']}: {'done' if status == 0 else 'failed with an error code'}{retried}", flush=True)
        except Exception as error:  # a task that died twice, or a bad binary
            failed_to_run.append(str(error))
            print(f"ray_batch: a task did not finish: {error}", file=sys.stderr, flush=True)
    ray.shutdown()
    for marker in Path(out).glob(".attempt-*"):
        marker.unlink()

    summary = subprocess.run([args.regrade, "batch", manifest, "--out", out, "--summary-only", "--quiet"], capture_output=True, text=True)
    if summary.returncode not in (0, 3):
        print(summary.stderr.strip(), file=sys.stderr)
        return 1
    totals = json.loads((Path(out) / "summary.json").read_text())
    print(f"ray_batch: {totals['done']} done, {totals['failed']} failed; wrote {Path(out) / 'summary.json'}", flush=True)
    if failed_to_run:
        return 1
    return 0 if totals["failed"] == 0 else 3


if __name__ == "__main__":
    sys.exit(main())
