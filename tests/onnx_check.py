"""Run an exported pronk policy in onnxruntime on the observations of a
JSON file and compare with the actions pronk computed for them.

usage: python3 onnx_check.py MODEL.onnx DATA.json
DATA.json: {"obs": [[...], ...], "actions": [[...], ...]}
Prints the largest absolute difference; exit 0 when it is under 1e-4,
1 otherwise, 3 when onnxruntime is not installed."""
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
inputs = [i.name for i in sess.get_inputs()]
outputs = [o.name for o in sess.get_outputs()]
assert inputs == ["obs"] and outputs == ["actions"], (inputs, outputs)
obs = np.asarray(data["obs"], dtype=np.float32)
got = sess.run(["actions"], {"obs": obs})[0]
want = np.asarray(data["actions"], dtype=np.float32)
assert got.shape == want.shape, (got.shape, want.shape)
diff = float(np.max(np.abs(got - want)))
print(f"max |onnxruntime - pronk| = {diff:.3g} over {got.size} actions")
sys.exit(0 if diff < 1e-4 else 1)
