"""The report's "Why the model differs" section draws and words the
attribution table and nothing else: planted tables with known shares."""

from __future__ import annotations

import numpy as np
import pandas as pd

import compare
from compare.report._attribution import attribution_text, fig_attribution

#: planted q/p of each step at the snapshots 1, 2 (snapshot 0: no strain)
Q = {"model": (0.10, 0.30), "coordination": (0.10, 0.30), "network": (0.09, 0.29),
     "sliding": (0.07, 0.27), "kinematics": (0.02, 0.22), "dem": (0.00, 0.20)}
P = {"model": 10.0, "coordination": 9.0, "network": 9.0, "sliding": 9.0, "kinematics": 9.0,
     "dem": 9.0}


def planted_table() -> pd.DataFrame:
    """Snapshots 0, 1, 2 at −ε22 = 0, 0.5 %, 1 %; the gap DEM − model is
    −0.1 at 1 and 2, shared network 10 %, sliding 20 %, kinematics 50 %,
    residual 20 % (coordination 0); p scaled by 0.9 in the coordination step."""
    rows = []
    for k, strain in enumerate((0.0, 0.005, 0.01)):
        q = {s: (0.0 if k == 0 else v[k - 1]) for s, v in Q.items()}
        q["residual"] = q["dem"] - q["kinematics"]
        gap = q["dem"] - q["model"]
        before = dict(zip(compare.ATTRIBUTION_STEPS[1:5], compare.ATTRIBUTION_STEPS[:4]))
        for step in compare.ATTRIBUTION_STEPS:
            share = np.nan
            if k and step in before:
                share = (q[step] - q[before[step]]) / gap
            elif k and step == "residual":
                share = q["residual"] / gap
            rows.append({"snapshot": k, "eps22_boundary": -strain, "step": step,
                         "q_over_p": q[step], "p": P.get(step, 0.0), "a_n": 0.0, "a_t": 0.0,
                         "sliding_fraction": 0.0, "Z": 4.0, "share_q_over_p": share})
    return pd.DataFrame(rows)


def test_sentences_state_the_planted_shares():
    text = attribution_text(planted_table(), strains=(0.005, 0.01))
    assert len(text) == 3
    for t, k in zip(text[:2], (1, 2)):
        assert f"(snapshot {k})" in t and "(DEM − model -0.100)" in t
        assert ("coordination +0 %, network +10 %, sliding +20 %, kinematics +50 %, "
                "residual +20 %") in t
        assert "the largest is kinematics" in t
    assert text[0].startswith("At −ε22 = 0.50 % (snapshot 1): q/p of the model 0.100, of the "
                              "DEM 0.000")
    assert "scales p by 0.900–0.900 and changes q/p by at most 0.0e+00" in text[2]


def test_the_kinematics_share_is_split_when_the_alone_table_is_given():
    t = planted_table()
    alone = pd.DataFrame([{"snapshot": k, "step": st, "share_q_over_p": v}
                          for k in (1, 2) for st, v in (("kinematics_normal", 0.1),
                                                        ("kinematics_tangential", 0.4))])
    text = attribution_text(t, strains=(0.01,), alone=alone)
    assert "The kinematics share splits into normal +10 %, tangential +40 %." in text[0]
    assert "splits" not in attribution_text(t, strains=(0.01,))[0]


def test_strains_beyond_the_run_and_an_empty_table():
    assert len(attribution_text(planted_table(), strains=(0.01, 0.05))) == 2
    assert attribution_text(planted_table().iloc[:0]) == ["The attribution ladder was not computed."]


def test_figure_stacks_the_shares_to_one_hundred_percent():
    fig, cap = fig_attribution(planted_table())
    ax_q, ax_s = fig.axes
    # left: one line per step but the residual, drawn at the three strains (%)
    assert len(ax_q.lines) == 6
    np.testing.assert_allclose(ax_q.lines[0].get_xdata(), [0.0, 0.5, 1.0])
    np.testing.assert_allclose(ax_q.lines[-1].get_ydata(), [0.0, 0.0, 0.20])
    # right: five bars (coordination … residual) at each of snapshots 1, 2
    bars = ax_s.patches
    assert len(bars) == 10
    heights = np.array([b.get_height() for b in bars]).reshape(5, 2)
    np.testing.assert_allclose(heights.sum(axis=0), [100.0, 100.0], atol=1e-9)
    np.testing.assert_allclose(heights[:, 0], [0.0, 10.0, 20.0, 50.0, 20.0], atol=1e-9)
    assert "attribution.csv" in cap
