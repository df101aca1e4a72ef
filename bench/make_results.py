#!/usr/bin/env python3
"""Turns bench/results/experiment.jsonl into docs/results.md, a CSV of every cell and PNG plots.

Usage: python3 bench/make_results.py [bench/results/experiment.jsonl] [docs]
"""
import csv
import json
import os
import statistics
import sys

src = sys.argv[1] if len(sys.argv) > 1 else "bench/results/experiment.jsonl"
docs = sys.argv[2] if len(sys.argv) > 2 else "docs"
cells = [json.loads(l) for l in open(src) if l.strip()]
os.makedirs(os.path.join(docs, "img"), exist_ok=True)

NAMES = {
    "a_qem_flat": "(a) qem flat", "b_qem_pn2": "(b) qem + PN2", "b_qem_pn4": "(b) qem + PN4", "b_qem_pn8": "(b) qem + PN8",
    "c_pn_flat": "pn flat", "c_pn_pn2": "(c) pn + PN2", "c_pn_pn4": "(c) pn + PN4", "c_pn_pn8": "(c) pn + PN8",
    "d_paper_flat": "(d) paper flat", "e_paper_pn2": "(e) paper + PN2", "e_paper_pn4": "(e) paper + PN4",
    "e_paper_pn8": "(e) paper + PN8", "f_meshopt": "(f) meshoptimizer", "g_cgal_lt": "(g) CGAL Lindstrom-Turk",
    "h_cgal_gh": "(h) CGAL Garland-Heckbert", "qem_flat_2x": "qem flat, 2x faces", "qem_flat_1.33x": "qem flat, 1.33x faces",
    "s_pn_surface_pn2": "pn, surface normals + PN2", "s_pn_surface_pn4": "pn, surface normals + PN4",
    "s_pn_surface_pn8": "pn, surface normals + PN8", "u_pn_fit_pn4": "pn, fitted normals + PN4",
    "v_pn_fitpos_pn2": "pn, fitted normals and positions, raw λ + PN2", "v_pn_fitpos_pn4": "pn, fitted normals and positions, raw λ + PN4",
    "v_pn_fitpos_pn8": "pn, fitted normals and positions, raw λ + PN8",
    "w_pn_fitpos_crease40_pn4": "pn, fitted normals and positions, raw λ, crease rule 40° + PN4",
    "x_pn_fitpos_lnorm_pn4": "the PN base alone (fitted normals and positions, normalized λ; the default before it was adaptive) + PN4",
    "m_pn_adaptive_default_pn4": "pn default, adaptive (`pnsimp simplify` without options) + PN4",
    "g_cgal_lt_2x": "CGAL Lindstrom-Turk, 2x faces",
    "y_pn_default_crease40_pn4": "pn default with creases at 40° (`--crease-angle 40`, with flat patches) + PN4",
    "z_pn_default_flat_pn4": "pn default with flat patches (`--flat-patches`) + PN4",
    "q_pn_default_qemtrial_pn4": "pn default with the QEM trial (`--qem-trial`) + PN4",
    "r_pn_crease40_qemtrial_pn4": "pn default with creases at 40° and the QEM trial (`--crease-angle 40 --qem-trial`) + PN4",
    "t_pn_crease40_qemtrial_hausdorff_pn4": "pn default with creases at 40°, the QEM trial and the Hausdorff pass "
                                            "(`--crease-angle 40 --qem-trial --hausdorff-pass`) + PN4",
}

# CSV of every cell
rows = []
for c in cells:
    for k, v in c["variants"].items():
        rows.append({"mesh": c["mesh"], "cat": c["cat"], "input_faces": c["input_faces"], "target": c["target"], "variant": k,
                     **{f: v.get(f) for f in ("faces", "vertices", "seconds", "max_rel", "mean_rel", "rms_rel", "bytes",
                                              "region_mean_rel", "region_rms_rel", "region_max_rel", "error")}})
with open(os.path.join(os.path.dirname(src), "experiment.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)


def val(c, k, f="mean_rel"):
    v = c["variants"].get(k, {})
    return v.get(f)


def pairs_of(x, y, f, subset):
    pairs = [(val(c, x, f), val(c, y, f)) for c in (cells if subset is None else subset)]
    return [(p, q) for p, q in pairs if p is not None and q is not None and q > 0]


def compare(x, y, f="mean_rel", subset=None):
    """In how many cells x < y, and the median ratio x / y."""
    pairs = pairs_of(x, y, f, subset)
    if not pairs:
        return "n/a"
    wins = sum(1 for p, q in pairs if p < q)
    return f"{wins} of {len(pairs)} cells, median ratio {statistics.median(p / q for p, q in pairs):.3f}"


ROUNDING = 1e-7  # of the diagonal: float32 resolution of a coordinate of that size


def share(x, y, f="mean_rel", subset=None, no_worse=False):
    """(wins, cells, share) of cells where x < y (or x <= y)."""
    pairs = pairs_of(x, y, f, subset)
    wins = sum(1 for p, q in pairs if (p <= q if no_worse else p < q))
    return wins, len(pairs), (wins / len(pairs) if pairs else 0.0)


out = []
out.append("# Results: the paper's experiment, reproduced\n")

# The one-screen summary first: the quality levels against the flat peers, by kind of mesh.
CATS = (("scan", "closed scans"), ("open", "open scans"), ("cad", "CAD parts"), ("dirty", "dirty inputs"))
SUMMARY = (
    ("default vs flat QEM, same faces", "m_pn_adaptive_default_pn4", "a_qem_flat", "rms_rel", False),
    ("default vs CGAL Lindstrom–Turk", "m_pn_adaptive_default_pn4", "g_cgal_lt", "rms_rel", False),
    ("default: Hausdorff no worse than flat QEM's", "m_pn_adaptive_default_pn4", "a_qem_flat", "max_rel", True),
    ("default vs flat QEM at 2× faces (equal vertex storage)", "m_pn_adaptive_default_pn4", "qem_flat_2x", "rms_rel", False),
    ("default vs CGAL Lindstrom–Turk at 2× faces", "m_pn_adaptive_default_pn4", "g_cgal_lt_2x", "rms_rel", False),
    ("default vs meshoptimizer", "m_pn_adaptive_default_pn4", "f_meshopt", "rms_rel", False),
    ("the PN base alone (the old default) vs flat QEM", "x_pn_fitpos_lnorm_pn4", "a_qem_flat", "rms_rel", False),
    ("best vs flat QEM, same faces", "t_pn_crease40_qemtrial_hausdorff_pn4", "a_qem_flat", "rms_rel", False),
    ("best: Hausdorff no worse than flat QEM's", "t_pn_crease40_qemtrial_hausdorff_pn4", "a_qem_flat", "max_rel", True),
    ("the paper's method + PN2 vs flat QEM", "e_paper_pn2", "a_qem_flat", "rms_rel", False),
    ("flat QEM vs meshoptimizer", "a_qem_flat", "f_meshopt", "rms_rel", False),
)
out.append("## In one screen\n")
out.append(f"Every mesh of the quality split of the test data ({len({c['mesh'] for c in cells})} meshes) at 1000, 2000, 3000 "
           f"and 5000 base faces and 1 % of the input ({len(cells)} cells). PN bases are measured through their PN surface "
           "at N = 4, flat meshes flat; *default* is `pnsimp simplify` without options (docs/method.md#the-adaptive-default), "
           "*best* `--quality best`. Each cell: the cells where the first has the lower RMS error (or, for Hausdorff, no "
           "higher) / the cells, and the median ratio of the two.\n")
out.append("| comparison | " + " | ".join(name for _, name in CATS) + " | all |")
out.append("|---|" + "---|" * (len(CATS) + 1))
for label, x, y, f, no_worse in SUMMARY:
    row = []
    for cat, _ in CATS + (("*", "all"),):
        sub = [c for c in cells if cat == "*" or c["cat"] == cat]
        w, n, _ = share(x, y, f, sub, no_worse)
        pairs = pairs_of(x, y, f, sub)
        row.append(f"{w}/{n}, {statistics.median(p / q for p, q in pairs):.2f}" if pairs else "n/a")
    out.append(f"| {label} | " + " | ".join(row) + " |")
out.append("")
m = "m_pn_adaptive_default_pn4"
if pairs_of(m, "a_qem_flat", "rms_rel", None):
    def pct(x, y, f="rms_rel", subset=None, no_worse=False):
        w, n, sh = share(x, y, f, subset, no_worse)
        return f"{w}/{n} ({100 * sh:.0f} %)"
    cad = [c for c in cells if c["cat"] == "cad"]
    tried = [c for c in cells if c["variants"].get(m, {}).get("candidates_tried")]
    kept = {}
    for c in tried:
        k = c["variants"][m].get("kept", "pn")
        kept[k] = kept.get(k, 0) + 1
    out.append(f"The default against the targets it was built for: RMS below flat QEM's in {pct(m, 'a_qem_flat')} of the "
               f"cells, below CGAL Lindstrom–Turk's in {pct(m, 'g_cgal_lt')}; Hausdorff no worse than flat QEM's in "
               f"{pct(m, 'a_qem_flat', 'max_rel', None, True)}; CAD cells with RMS no worse than flat QEM's: "
               f"{pct(m, 'a_qem_flat', 'rms_rel', cad, True)}; at equal vertex storage, RMS below flat QEM at twice the faces "
               f"in {pct(m, 'qem_flat_2x')} and below CGAL Lindstrom–Turk at twice the faces in {pct(m, 'g_cgal_lt_2x')}. "
               f"Its candidates ran in {len(tried)} of {len(cells)} cells (kept: "
               + ", ".join(f"{k} {n}" for k, n in sorted(kept.items())) + ").\n")
out.append("Generated by `bash bench/run-experiment.sh` (it builds `pnsimp_experiment`, runs it over every mesh of the "
           "`quality` split of `../shared/data`, then runs this script). Error is pnsimp's Metro-style symmetric distance "
           f"to the input ({cells[0]['samples']:,} area samples per direction, plus edge and vertex samples for the max), "
           "in % of the input's bounding-box diagonal. Machine: 2 cores, Debian 12.\n")
out.append("## Summary (mean error)\n")
for n in (2, 4, 8):
    out.append(f"- N = {n}: (e) paper + PN{n} beats (a) qem flat in {compare(f'e_paper_pn{n}', 'a_qem_flat')}; "
               f"beats (b) qem + PN{n} in {compare(f'e_paper_pn{n}', f'b_qem_pn{n}')}; "
               f"beats (g) CGAL Lindstrom-Turk in {compare(f'e_paper_pn{n}', 'g_cgal_lt')}.")
for n in (2, 4, 8):
    out.append(f"- N = {n}: (c) pn (the paper's raw λ mix, carried normals) + PN{n} beats (a) in {compare(f'c_pn_pn{n}', 'a_qem_flat')}; "
               f"beats (g) in {compare(f'c_pn_pn{n}', 'g_cgal_lt')}.")
out.append(f"- Flat peers: (a) pnsimp qem vs (f) meshoptimizer: {compare('a_qem_flat', 'f_meshopt')}; "
           f"(a) vs (g) CGAL Lindstrom-Turk: {compare('a_qem_flat', 'g_cgal_lt')}; "
           f"(a) vs (h) CGAL Garland-Heckbert: {compare('a_qem_flat', 'h_cgal_gh')}.")
out.append(f"- Equal storage (docs/method.md#measuring-the-output): (e) paper + PN4 at K faces vs qem flat at 2K faces (equal vertex data): "
           f"{compare('e_paper_pn4', 'qem_flat_2x')}; vs qem flat at 1.33K faces (equal bytes): {compare('e_paper_pn4', 'qem_flat_1.33x')}.")
out.append(f"- Feature region (samples nearest the top 30 % of F): (d) paper flat vs (a) qem flat: "
           f"{compare('d_paper_flat', 'a_qem_flat', 'region_mean_rel')}; (e) paper + PN2 vs (c) pn + PN2 (what the feature "
           f"weights buy): {compare('e_paper_pn2', 'c_pn_pn2', 'region_mean_rel')}.\n")
out.append("A ratio below 1 means the first variant has the lower error.\n")
ISSUE_TARGETS = (1000, 2000, 3000, 5000)
fixed = [c for c in cells if c["target"] in ISSUE_TARGETS]
out.append("## Beyond the paper: the fitted PN surface\n")
out.append("In this section and below, *default* is the PN base alone (the fit of normals and positions, no creases, "
           "no candidates): the default before it became adaptive (docs/method.md#the-adaptive-default). The "
           "adaptive default has its own row.\n")
out.append("Cells at 1000, 2000, 3000 and 5000 base faces (the 1 % cells left out), PN surface tessellated at N = 4, "
           "mean error unless said. Variants: *surface*, base vertices moved to the input with its smoothed normals; "
           "*fit normals*, then a least-squares fit of the normals to the input (`--normals fit`); *fit normals and "
           "positions* (`--normals fit --fit-positions`, what `--normals auto` does for `--metric pn`), these three with "
           "the paper's raw λ mix (`--lambda-mix raw`); *default*, the fit of normals and positions with the normalized "
           "λ mix (`--lambda-mix normalized --lambda 0.6,0.39,0.01`, the defaults). "
           "Compared with (a) pnsimp flat QEM at the same faces, (g) CGAL Lindstrom-Turk flat at the same faces, and "
           "pnsimp flat QEM at twice the faces (the same vertex storage as a PN base: a normal per vertex).\n")
out.append("| variant | beats (a) qem, same faces | beats (g) CGAL LT, same faces | beats qem at 2x faces | Hausdorff no worse than (a) | RMS beats (a) |")
out.append("|---|---|---|---|---|---|")
def cellfmt(x, y, f="mean_rel", subset=None, no_worse=False):
    w, n, sh = share(x, y, f, subset, no_worse)
    pairs = pairs_of(x, y, f, subset)
    med = statistics.median(p / q for p, q in pairs) if pairs else float("nan")
    return f"{w}/{n} ({100 * sh:.0f} %), median ratio {med:.3f}"
for k, label in (("s_pn_surface_pn4", "surface + PN4"), ("u_pn_fit_pn4", "fit normals + PN4"),
                 ("v_pn_fitpos_pn4", "fit normals and positions + PN4"), ("v_pn_fitpos_pn2", "fit normals and positions + PN2"),
                 ("v_pn_fitpos_pn8", "fit normals and positions + PN8"), ("x_pn_fitpos_lnorm_pn4", "the PN base alone (the old default) + PN4"),
                 ("m_pn_adaptive_default_pn4", "**default (adaptive) + PN4**"),
                 ("z_pn_default_flat_pn4", "default, flat patches + PN4"),
                 ("y_pn_default_crease40_pn4", "**default, creases 40° + PN4**"),
                 ("q_pn_default_qemtrial_pn4", "default, QEM trial + PN4"),
                 ("r_pn_crease40_qemtrial_pn4", "**default, creases 40°, QEM trial + PN4**"),
                 ("t_pn_crease40_qemtrial_hausdorff_pn4", "**default, creases 40°, QEM trial, Hausdorff pass + PN4**")):
    if not pairs_of(k, "a_qem_flat", "mean_rel", fixed):
        continue
    out.append(f"| {label} | {cellfmt(k, 'a_qem_flat', subset=fixed)} | {cellfmt(k, 'g_cgal_lt', subset=fixed)} | "
               f"{cellfmt(k, 'qem_flat_2x', subset=fixed)} | {cellfmt(k, 'a_qem_flat', 'max_rel', fixed, True)} | "
               f"{cellfmt(k, 'a_qem_flat', 'rms_rel', fixed)} |")
out.append("")
best = "x_pn_fitpos_lnorm_pn4"
raw = "v_pn_fitpos_pn4"
creased = "y_pn_default_crease40_pn4"
flat = "z_pn_default_flat_pn4"
trial = "q_pn_default_qemtrial_pn4"
trial_creased = "r_pn_crease40_qemtrial_pn4"
hausdorff = "t_pn_crease40_qemtrial_hausdorff_pn4"
def target_lines(k, title):
    checks = [("beats (a) qem flat, same faces", share(k, "a_qem_flat", subset=fixed), 0.9),
              ("beats (g) CGAL Lindstrom-Turk, same faces", share(k, "g_cgal_lt", subset=fixed), 0.9),
              ("beats qem flat at 2x the faces", share(k, "qem_flat_2x", subset=fixed), 0.5),
              ("Hausdorff no worse than (a)", share(k, "a_qem_flat", "max_rel", fixed, True), 0.9)]
    out.append(f"Targets of the issue, for {title} (mean error):\n")
    for label, (w, n, sh), goal in checks:
        out.append(f"- {label}: {w} of {n} cells = {100 * sh:.1f} % (target {100 * goal:.0f} %): "
                   f"**{'holds' if sh >= goal else 'missed'}**.")
    # The strict reading above counts a difference of one rounding as a loss; a second reading
    # (not the target's verdict) counts as ties the cells within ROUNDING of the diagonal: the
    # resolution of float32 coordinates, which most inputs are stored in.
    ties = [c for c in fixed if (p := val(c, k, "max_rel")) is not None and (q := val(c, "a_qem_flat", "max_rel"))
            is not None and q < p <= q + ROUNDING]
    w, n, _ = share(k, "a_qem_flat", "max_rel", fixed, True)
    if ties:
        out.append(f"- Hausdorff no worse than (a) within {ROUNDING:g} of the diagonal (float32 rounding; not the "
                   f"target's reading): {w + len(ties)} of {n} cells = {100 * (w + len(ties)) / n:.1f} % (ties: " +
                   ", ".join(f"{c['mesh']} {c['target']}" for c in ties) + ").")
    out.append("")
target_lines(best, "the PN base alone (the old default) + PN4")
if pairs_of(creased, "a_qem_flat", "mean_rel", fixed):
    target_lines(creased, "the default with `--crease-angle 40` + PN4 (creases kept, stored as split vertices; "
                          "flat patches on, as they are with any crease angle)")
    out.append(f"What `--crease-angle 40` buys over the default, both + PN4: mean lower in "
               f"{compare(creased, best, subset=fixed)}; by kind: " +
               "; ".join(f"{name} {compare(creased, best, subset=[c for c in fixed if c['cat'] == cat])}"
                         for cat, name in (("scan", "closed scans"), ("open", "open scans"), ("cad", "CAD"), ("dirty", "dirty inputs"))) +
               ". It stays off by default: it costs a few scans (those with many sharp folds) and splits the base "
               "along its creases, which a user who wants one closed mesh does not expect.\n")
def against(k, base):
    """(cell, k's figures, base's figures) of the fixed cells with both, and those where k's output differed."""
    both = [(c, c["variants"][k], c["variants"][base]) for c in fixed if k in c["variants"] and base in c["variants"]]
    return both, [(c, y, x) for c, y, x in both if y["mean_rel"] != x["mean_rel"] or y["max_rel"] != x["max_rel"]]
if pairs_of(flat, "a_qem_flat", "mean_rel", fixed):
    target_lines(flat, "the default with `--flat-patches` + PN4 (flat patches without creases)")
    fb, changed = against(flat, best)
    out.append(f"What flat patches buy over the default, both + PN4: the output changed in {len(changed)} of {len(fb)} cells "
               f"(in the others no face qualified or the check undid them); mean lower in "
               f"{sum(z['mean_rel'] < x['mean_rel'] for _, z, x in changed)} of them, "
               f"median ratio {statistics.median(z['mean_rel'] / x['mean_rel'] for _, z, x in changed) if changed else float('nan'):.3f}, "
               f"best {min((z['mean_rel'] / x['mean_rel'] for _, z, x in changed), default=float('nan')):.3f}, "
               f"worst {max((z['mean_rel'] / x['mean_rel'] for _, z, x in changed), default=float('nan')):.3f}; Hausdorff lower in "
               f"{sum(z['max_rel'] < x['max_rel'] for _, z, x in changed)}; vertices of the PN4 tessellation, median ratio "
               f"{statistics.median(z['vertices'] / x['vertices'] for _, z, x in fb):.3f}, largest "
               f"{max(z['vertices'] / x['vertices'] for _, z, x in fb):.2f}. Off by default without creases: the base is "
               "split along the flat patches' edges, no longer one closed mesh by index.\n")
def trial_lines(k, base, title):
    tb, changed = against(k, base)
    if not tb:
        return
    target_lines(k, title)
    where = ", ".join(f"{c['mesh']} {c['target']}" for c, _, _ in changed) or "none"
    out.append(f"What the QEM trial buys over the same run without it, both + PN4: the output differs (a base from "
               f"flat QEM's collapses kept) in "
               f"{len(changed)} of {len(tb)} cells ({where}); "
               f"mean lower in {sum(q['mean_rel'] < x['mean_rel'] for _, q, x in changed)} of them, RMS in "
               f"{sum(q['rms_rel'] < x['rms_rel'] for _, q, x in changed)}, median ratio of the mean "
               f"{statistics.median(q['mean_rel'] / x['mean_rel'] for _, q, x in changed) if changed else float('nan'):.3f}, best "
               f"{min((q['mean_rel'] / x['mean_rel'] for _, q, x in changed), default=float('nan')):.3f}, worst "
               f"{max((q['mean_rel'] / x['mean_rel'] for _, q, x in changed), default=float('nan')):.3f}; Hausdorff lower in "
               f"{sum(q['max_rel'] < x['max_rel'] for _, q, x in changed)} of them; time (simplification), median ratio "
               f"{statistics.median(q['seconds'] / x['seconds'] for _, q, x in tb):.2f}.\n")
trial_lines(trial, best, "the default with `--qem-trial` + PN4 (flat QEM's collapses placed and fitted too, the lower "
                         "measured RMS kept)")
trial_lines(trial_creased, creased, "the default with `--crease-angle 40 --qem-trial` + PN4")
hb, hchanged = against(hausdorff, trial_creased)
if hb:
    target_lines(hausdorff, "the default with `--crease-angle 40 --qem-trial --hausdorff-pass` + PN4")
    out.append(f"What the Hausdorff pass buys over the same run without it (`--crease-angle 40 --qem-trial`), both + PN4: "
               f"the output differs in {len(hchanged)} of {len(hb)} cells; Hausdorff lower in "
               f"{sum(z['max_rel'] < x['max_rel'] for _, z, x in hchanged)} of them, higher in "
               f"{sum(z['max_rel'] > x['max_rel'] for _, z, x in hchanged)}, median ratio "
               f"{statistics.median(z['max_rel'] / x['max_rel'] for _, z, x in hchanged) if hchanged else float('nan'):.3f}, best "
               f"{min((z['max_rel'] / x['max_rel'] for _, z, x in hchanged), default=float('nan')):.3f}; mean lower in "
               f"{sum(z['mean_rel'] < x['mean_rel'] for _, z, x in hchanged)}, median ratio "
               f"{statistics.median(z['mean_rel'] / x['mean_rel'] for _, z, x in hchanged) if hchanged else float('nan'):.3f}, worst "
               f"{max((z['mean_rel'] / x['mean_rel'] for _, z, x in hchanged), default=float('nan')):.3f}; "
               f"time (simplification), median ratio {statistics.median(z['seconds'] / x['seconds'] for _, z, x in hb):.2f} "
               f"(each variant's times are from the session that ran it; the VM's speed varies by up to 1.7× between sessions).\n")
out.append("What the normalized λ mix buys (issue 5 item 2): the default against the same fit of normals and "
           "positions with the paper's raw mix, both + PN4: mean lower in "
           f"{compare(best, raw, subset=fixed)}; RMS lower in {compare(best, raw, 'rms_rel', fixed)}; Hausdorff lower in "
           f"{compare(best, raw, 'max_rel', fixed)}.\n")
out.append("By kind of mesh, default + PN4, and with `--crease-angle 40` (wins / cells):\n")
out.append("| comparison | " + " | ".join(name for _, name in [("scan", "closed scans"), ("open", "open scans"), ("cad", "CAD"), ("dirty", "dirty inputs")]) + " |")
out.append("|---|---|---|---|---|")
for k, suffix in ((best, ""), (creased, ", creases 40°"), (trial_creased, ", creases 40°, QEM trial"),
                  (hausdorff, ", creases 40°, QEM trial, Hausdorff pass")):
    if not pairs_of(k, "a_qem_flat", "mean_rel", fixed):
        continue
    for y, f, label, nw in (("a_qem_flat", "mean_rel", "beats (a)", False), ("g_cgal_lt", "mean_rel", "beats (g) LT", False),
                            ("qem_flat_2x", "mean_rel", "beats qem 2x", False), ("a_qem_flat", "max_rel", "Hausdorff no worse than (a)", True)):
        row = []
        for cat in ("scan", "open", "cad", "dirty"):
            w, n, sh = share(k, y, f, [c for c in fixed if c["cat"] == cat], nw)
            row.append(f"{w}/{n}")
        out.append(f"| {label}{suffix} | " + " | ".join(row) + " |")
out.append("")
out.append("By base size, default + PN4 (wins / cells against (a), (g), qem 2x):\n")
out.append("| base faces | vs (a) | vs (g) LT | vs qem 2x |")
out.append("|---:|---|---|---|")
for t in ISSUE_TARGETS:
    sub = [c for c in fixed if c["target"] == t]
    row = [share(best, y, subset=sub) for y in ("a_qem_flat", "g_cgal_lt", "qem_flat_2x")]
    out.append(f"| {t} | " + " | ".join(f"{w}/{n}" for w, n, _ in row) + " |")
out.append("")
cad = [c for c in fixed if c["cat"] == "cad"]
if cad:
    out.append("CAD parts, RMS error in % of the diagonal (the crease rule's target: PN no worse than flat QEM):\n")
    out.append("| mesh | base faces | (a) qem flat | default + PN4 | default, creases 40° + PN4 | fit, raw λ + PN4 | fit, raw λ, creases 40° + PN4 |")
    out.append("|---|---:|---:|---:|---:|---:|---:|")
    for c in cad:
        g = lambda k: (f"{100 * val(c, k, 'rms_rel'):.4f}" if val(c, k, 'rms_rel') is not None else "–")
        out.append(f"| {c['mesh']} | {c['target']} | {g('a_qem_flat')} | {g(best)} | {g(creased)} | {g(raw)} | {g('w_pn_fitpos_crease40_pn4')} |")
    w, n, sh = share(best, "a_qem_flat", "rms_rel", cad, True)
    w3, n3, sh3 = share(creased, "a_qem_flat", "rms_rel", cad, True)
    w2, n2, sh2 = share("w_pn_fitpos_crease40_pn4", "a_qem_flat", "rms_rel", cad, True)
    out.append(f"\nRMS no worse than (a): default {w} of {n} CAD cells; the default with creases at 40° {w3} of {n3}; "
               f"the raw λ fit with creases at 40° {w2} of {n2}.\n")
for n in (2, 4, 8):
    out.append(f"- N = {n}: pn with surface normals + PN{n} vs the paper's carried normals (c): {compare(f's_pn_surface_pn{n}', f'c_pn_pn{n}')}; "
               f"fit normals and positions (raw λ) vs (c): {compare(f'v_pn_fitpos_pn{n}', f'c_pn_pn{n}')}.")
out.append("")
# Per category: where the method wins and where it does not.
CATS = [("scan", "closed scans"), ("open", "open scans"), ("cad", "CAD, sharp features"), ("dirty", "dirty inputs")]
out.append("## By kind of mesh (mean error; wins / cells, median ratio)\n")
pairs_to_show = [("e_paper_pn2", "a_qem_flat", "(e) paper + PN2 vs (a)"), ("c_pn_pn2", "a_qem_flat", "(c) pn + PN2 vs (a)"),
                 ("s_pn_surface_pn4", "a_qem_flat", "pn surface + PN4 vs (a)"), (best, "a_qem_flat", "the PN base alone + PN4 vs (a)"),
                 (best, "g_cgal_lt", "the PN base alone + PN4 vs (g) LT"),
                 (best, "qem_flat_2x", "pn default + PN4 vs qem 2x faces"),
                 (creased, "a_qem_flat", "pn default, creases 40° + PN4 vs (a)"),
                 (creased, "g_cgal_lt", "pn default, creases 40° + PN4 vs (g) LT"),
                 (trial_creased, "a_qem_flat", "pn creases 40°, QEM trial + PN4 vs (a)"),
                 (trial_creased, "g_cgal_lt", "pn creases 40°, QEM trial + PN4 vs (g) LT"),
                 (trial_creased, "qem_flat_2x", "pn creases 40°, QEM trial + PN4 vs qem 2x faces"),
                 (hausdorff, "a_qem_flat", "pn creases 40°, QEM trial, Hausdorff pass + PN4 vs (a)"),
                 ("a_qem_flat", "g_cgal_lt", "(a) vs (g) LT"),
                 ("a_qem_flat", "f_meshopt", "(a) vs (f) meshoptimizer")]
out.append("| comparison | " + " | ".join(name for _, name in CATS) + " |")
out.append("|---|" + "---|" * len(CATS))
for x, y, label in pairs_to_show:
    row = []
    for cat, _ in CATS:
        sub = [c for c in cells if c["cat"] == cat]
        row.append(compare(x, y, "mean_rel", sub).replace(" cells, median ratio", ",").replace(" of ", "/"))
    out.append(f"| {label} | " + " | ".join(row) + " |")
out.append("")

PLOTS_AT = len(out)
# Per-mesh tables
out.append("## Every cell\n")
out.append("Hausdorff / mean / RMS in % of the diagonal; time in seconds (simplification only); bytes of the base mesh "
           "(float32 positions, float32 normals for a PN base, int32 indices).\n")
keys = ["a_qem_flat", "b_qem_pn4", "c_pn_pn2", "c_pn_pn4", "c_pn_pn8", "d_paper_flat", "e_paper_pn2", "e_paper_pn4", "e_paper_pn8",
        "s_pn_surface_pn2", "s_pn_surface_pn4", "s_pn_surface_pn8", "u_pn_fit_pn4", "v_pn_fitpos_pn2", "v_pn_fitpos_pn4",
        "v_pn_fitpos_pn8", "w_pn_fitpos_crease40_pn4", "x_pn_fitpos_lnorm_pn4", "z_pn_default_flat_pn4",
        "y_pn_default_crease40_pn4", "q_pn_default_qemtrial_pn4", "r_pn_crease40_qemtrial_pn4",
        "t_pn_crease40_qemtrial_hausdorff_pn4", "f_meshopt", "g_cgal_lt", "h_cgal_gh", "qem_flat_2x", "qem_flat_1.33x"]
for c in cells:
    out.append(f"### {c['mesh']} ({c['cat']}, {c['input_faces']:,} faces) at {c['target']:,} base faces\n")
    out.append("| variant | faces | Hausdorff % | mean % | RMS % | time s | bytes |")
    out.append("|---|---:|---:|---:|---:|---:|---:|")
    for k in keys:
        v = c["variants"].get(k)
        if not v:
            continue
        if "error" in v and "mean_rel" not in v:
            out.append(f"| {NAMES[k]} | – | – | – | – | – | {v['error']} |")
            continue
        out.append(f"| {NAMES[k]} | {v['faces']} | {100 * v['max_rel']:.4f} | {100 * v['mean_rel']:.4f} | "
                   f"{100 * v['rms_rel']:.4f} | {v['seconds']:.3f} | {v['bytes']:,} |")
    out.append("")

# Plots: mean error against base faces per mesh
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    meshes = sorted({c["mesh"] for c in cells})
    plots = []
    for m in meshes:
        mc = sorted([c for c in cells if c["mesh"] == m], key=lambda c: c["target"])
        if len(mc) < 2:
            continue
        fig, ax = plt.subplots(figsize=(6, 4))
        for k in ("a_qem_flat", "c_pn_pn4", "e_paper_pn4", "s_pn_surface_pn4", "x_pn_fitpos_lnorm_pn4", "f_meshopt", "g_cgal_lt", "qem_flat_2x"):
            pts = [(c["target"], 100 * val(c, k)) for c in mc if val(c, k) is not None]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=NAMES[k])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("base faces")
        ax.set_ylabel("mean error, % of diagonal")
        ax.set_title(m)
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = os.path.join(docs, "img", f"error_{m}.png")
        fig.savefig(path, dpi=90)
        plt.close(fig)
        plots.append((m, os.path.relpath(path, docs)))
    out.insert(PLOTS_AT, "## Plots: mean error against base faces\n\n" + "\n".join(f"![{m}]({p})" for m, p in plots) + "\n")
except ImportError:
    out.insert(PLOTS_AT, "(matplotlib is not installed: no plots.)\n")

# Pictures made by bench/make-figures.sh (one per mesh family), if present.
FIGURES = [("figure_bunny_closed_1000.png", "Closed scan: bunny_closed_pmp.off at 1000 base faces"),
           ("figure_camelhead_1000.png", "Open surface: camelhead_igl.off at 1000 base faces"),
           ("figure_fandisk_1000_crease40.png", "CAD part with sharp features: fandisk_c3d.obj at 1000 base faces, crease rule at 40°")]
have = [(f, t) for f, t in FIGURES if os.path.exists(os.path.join(docs, "img", f))]
if have:
    pics = ["## Pictures", "",
            "`bash bench/make-figures.sh` (`pnsimp figure`): original | pnsimp QEM flat | PN base edges over its PN surface; "
            "PN tessellated at N = 4 | QEM error heat map | PN error heat map (both heat maps on one scale: distance of the "
            "surface to the original, % of its diagonal). Captions give the measured symmetric Hausdorff and RMS distance.", ""]
    for f, t in have:
        pics += [f"### {t}", "", f"![{t}](img/{f})", ""]
    out.insert(PLOTS_AT, "\n".join(pics))

open(os.path.join(docs, "results.md"), "w").write("\n".join(out) + "\n")
print("\n".join(out[:16]))
