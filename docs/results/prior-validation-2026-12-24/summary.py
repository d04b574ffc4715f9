"""Applies PLAN.md's rule to the candidates' validation rollouts.

usage: python3 summary.py DIR   (DIR holds TASK/CANDIDATE.json; writes DIR/summary.json)
"""
import json
import math
import os
import sys

ROOT = sys.argv[1]
ORDER = ["grasp", "push-easy", "push-hard", "nav"]
summary = {}
rows = []
for task in ORDER:
    tdir = os.path.join(ROOT, task)
    if not os.path.isdir(tdir) or not os.path.exists(os.path.join(tdir, "preset.json")):
        continue
    runs = {}
    for name in sorted(os.listdir(tdir), key=lambda f: (f != "preset.json", f)):
        if name.endswith(".json"):
            runs[name[:-5]] = json.load(open(os.path.join(tdir, name)))
    base = {e["index"]: e["success"] for e in runs["preset"]["per_episode"]}
    n = len(base)
    task_rows = []
    for cand, d in runs.items():
        ok = {e["index"]: e["success"] for e in d["per_episode"]}
        if set(ok) != set(base):
            sys.exit(f"{task}/{cand}: not the preset's environments")
        b = sum(1 for i in ok if ok[i] and not base[i])
        c = sum(1 for i in ok if base[i] and not ok[i])
        diff = (b - c) / n
        se = math.sqrt(max(b + c - (b - c) ** 2 / n, 0.0)) / n
        task_rows.append({
            "candidate": cand,
            "successes": sum(ok.values()),
            "success_rate": d["success_rate"],
            "mean_cost": d["mean_cost"],
            "only_candidate": b,
            "only_preset": c,
            "difference": diff,
            "standard_error": se,
            "beats_preset": cand != "preset" and diff > 2 * se,
            "train": d.get("train"),
        })
    better = [r for r in task_rows if r["beats_preset"]]
    choice = max(better, key=lambda r: r["difference"])["candidate"] if better else "preset"
    summary[task] = {"environments": n, "choice": choice, "candidates": task_rows}
    for r in task_rows:
        rows.append(f"| {task} | `{r['candidate']}` | {r['success_rate']:.3f} ({r['successes']}) | "
                    f"{r['mean_cost']:.4f} | {r['only_candidate']} / {r['only_preset']} | "
                    f"{r['difference']:+.3f} | {r['standard_error']:.3f} | "
                    f"{'**chosen**' if r['candidate'] == choice else ''} |")
json.dump(summary, open(os.path.join(ROOT, "summary.json"), "w"), indent=1)
print("| task | candidate | validation success (of 1000) | mean cost | only it / only preset | difference | standard error | |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
print("\n".join(rows))
