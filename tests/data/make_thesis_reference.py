import json
import warnings

warnings.simplefilter("ignore")
from wavegrity.cases import load_case  # noqa: E402 - after the warnings filter
from wavegrity.dynamics.run import simulate  # noqa: E402

out = {}
for name, over in [
    ("thesis_heave", {}),
    ("thesis_tensegrity", {}),
    ("thesis_heave", {"pto.damping": 2000.0}),
    ("thesis_tensegrity", {"pto.damping": 300.0}),
    ("irregular_heave", {}),
]:
    c = load_case(f"examples/{name}.toml", over)
    c = c.with_overrides({"simulation.duration": 60.0 if "irregular" not in name else 200.0})
    ds = simulate(c)
    key = name + json.dumps(over)
    out[key] = {
        "mean_power": float(ds.mean_power),
        "mean_absorbed_power": float(ds.mean_absorbed_power),
        "position_end": ds.position.isel(time=-1).values.tolist(),
        "position_mid": ds.position.isel(time=len(ds.time) // 2).values.tolist(),
        "per_period": ds.mean_power_per_period.values.tolist(),
    }
json.dump(out, open("/tmp/ref/ref.json", "w"), indent=1)
print("ok")
