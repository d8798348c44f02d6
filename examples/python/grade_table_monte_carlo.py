"""The tolerance-robust grade table (a Monte Carlo per accuracy class) into a pandas DataFrame.

    python examples/python/grade_table_monte_carlo.py [target N/um] [draws]

`optimise(robust=True, target_stiffness=...)` runs, for each ISO 3408-3 accuracy class of the
component error model (lead, per-roller and eccentricity errors; docs/model.md A65-A66), the
CVaR design of clearance or preload over `draws` machining-error draws, verified by a fresh
Monte Carlo (docs/robust.md), and names the coarsest class whose verified 5 % quantile of the
band stiffness meets the target. About two minutes on the default on two cores.
"""

import sys

import pandas as pd

import rollerscrew

target_n_per_um = float(sys.argv[1]) if len(sys.argv) > 1 else 100.0
draws = int(sys.argv[2]) if len(sys.argv) > 2 else 100
r = rollerscrew.Screw().optimise(robust=True, samples=draws,
                                 target_stiffness=target_n_per_um * 1e6)
df = r.grades.to_dataframe()
df["clearance_um"] = df["clearance"] * 1e6
df["quantile_N_per_um"] = df["quantile_stiffness"] / 1e6
pd.set_option("display.width", 160)
pd.set_option("display.max_columns", None)
pd.set_option("display.max_colwidth", 48)
pd.set_option("display.float_format", "{:.4g}".format)
print(df[["grade", "accuracy_class", "clearance_um", "preload", "quantile_N_per_um", "reason"]])
print(f"coarsest class meeting {target_n_per_um:g} N/um: {r.grade}")
