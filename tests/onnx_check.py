"""Run an exported pronk policy in onnxruntime on the observations of a
JSON file and compare with the actions pronk computed for them.

usage: python3 onnx_check.py MODEL.onnx DATA.json
DATA.json: {"steps": [{"obs": [[...], ...], "actions": [[...], ...]}, ...],
            "state": [[name_in, name_out, hidden, rows_per_obs_row], ...]}
Steps run in order; a recurrent model's state outputs (zeros at first)
are fed back as the next step's inputs. Prints the largest absolute
difference; exit 0 when it is under 1e-4, 1 otherwise, 3 when onnxruntime
is not installed."""
import json
import sys

try:
    import numpy as np
    import onnxruntime as ort
except ImportError as e:
    print(f"onnxruntime not available: {e}")
    sys.exit(3)

model, data = sys.argv[1], json.load(open(sys.argv[2]))
sess = ort.InferenceSession(model, providers=["CPUExecutionProvider"])
state = data.get("state", [])
want_inputs = ["obs"] + [s[0] for s in state]
want_outputs = ["actions"] + [s[1] for s in state]
inputs = sorted(i.name for i in sess.get_inputs())
outputs = sorted(o.name for o in sess.get_outputs())
assert inputs == sorted(want_inputs), (inputs, want_inputs)
assert outputs == sorted(want_outputs), (outputs, want_outputs)
batch = len(data["steps"][0]["obs"])
def rows(s):
    """A state's rows: one per observation row, or per agent (MAPPO)."""
    return batch * (s[3] if len(s) > 3 else 1)


h = {s[0]: np.zeros((1, rows(s), s[2]), dtype=np.float32) for s in state}
diff, count = 0.0, 0
for step in data["steps"]:
    feed = {"obs": np.asarray(step["obs"], dtype=np.float32), **h}
    out = sess.run(want_outputs, feed)
    want = np.asarray(step["actions"], dtype=np.float32)
    assert out[0].shape == want.shape, (out[0].shape, want.shape)
    diff = max(diff, float(np.max(np.abs(out[0] - want))))
    count += want.size
    h = {s[0]: out[1 + k] for k, s in enumerate(state)}
print(f"max |onnxruntime - pronk| = {diff:.3g} over {count} actions in {len(data['steps'])} steps")
if state:
    # The state matters: with it zeroed at every step, later steps differ.
    zero = {s[0]: np.zeros((1, rows(s), s[2]), dtype=np.float32) for s in state}
    last = data["steps"][-1]
    out = sess.run(["actions"], {"obs": np.asarray(last["obs"], dtype=np.float32), **zero})[0]
    stateless = float(np.max(np.abs(out - np.asarray(last["actions"], dtype=np.float32))))
    print(f"last step with the state zeroed instead: max difference {stateless:.3g}")
    if stateless < 10 * max(diff, 1e-6):
        print("the recurrent state made no difference: the check would not see it missing")
        sys.exit(1)
sys.exit(0 if diff < 1e-4 else 1)
