//! ONNX models written directly in protobuf's wire format from ONNX's
//! published schema (`onnx.proto`, IR version 8, opset 17): Burn has no
//! ONNX writer. Only what a feed-forward policy needs: float tensors as
//! initialisers, `Gemm`, `Elu` and `Tanh` nodes, one input and one output
//! with a symbolic batch dimension.

/// Protobuf wire types.
const VARINT: u32 = 0;
const LEN: u32 = 2;
const FIXED32: u32 = 5;

/// One protobuf message being written.
#[derive(Default)]
struct Message(Vec<u8>);

impl Message {
    fn varint(&mut self, mut v: u64) {
        loop {
            let byte = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                self.0.push(byte);
                return;
            }
            self.0.push(byte | 0x80);
        }
    }
    fn key(&mut self, field: u32, wire: u32) {
        self.varint(((field << 3) | wire) as u64);
    }
    fn int(&mut self, field: u32, v: i64) -> &mut Self {
        self.key(field, VARINT);
        self.varint(v as u64);
        self
    }
    fn bytes(&mut self, field: u32, b: &[u8]) -> &mut Self {
        self.key(field, LEN);
        self.varint(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }
    fn string(&mut self, field: u32, s: &str) -> &mut Self {
        self.bytes(field, s.as_bytes())
    }
    fn message(&mut self, field: u32, m: Message) -> &mut Self {
        self.bytes(field, &m.0)
    }
    fn float(&mut self, field: u32, v: f32) -> &mut Self {
        self.key(field, FIXED32);
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
}

/// ONNX's `TensorProto.DataType.FLOAT`.
const FLOAT: i64 = 1;

/// An activation between layers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnnxActivation {
    /// `Elu` with α = 1.
    Elu,
    /// `Tanh`.
    Tanh,
}

/// A dense layer `y = x W + b`: `weight` row-major `[inputs, outputs]`.
#[derive(Clone, Debug)]
pub struct DenseLayer {
    /// Input width.
    pub inputs: usize,
    /// Output width.
    pub outputs: usize,
    /// `[inputs · outputs]`, row `i` the weights from input `i`.
    pub weight: Vec<f32>,
    /// `[outputs]`.
    pub bias: Vec<f32>,
}

/// A `TensorProto` initialiser.
fn tensor(name: &str, dims: &[usize], data: &[f32]) -> Message {
    let mut m = Message::default();
    for d in dims {
        m.int(1, *d as i64);
    }
    m.int(2, FLOAT).string(8, name);
    let raw: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    m.bytes(9, &raw);
    m
}

/// A `ValueInfoProto` of a float tensor `[batch, width]`.
fn value_info(name: &str, width: usize) -> Message {
    let dim = |f: &dyn Fn(&mut Message)| {
        let mut d = Message::default();
        f(&mut d);
        d
    };
    let mut shape = Message::default();
    shape.message(
        1,
        dim(&|d| {
            d.string(2, "batch");
        }),
    );
    shape.message(
        1,
        dim(&|d| {
            d.int(1, width as i64);
        }),
    );
    let mut tensor_type = Message::default();
    tensor_type.int(1, FLOAT).message(2, shape);
    let mut ty = Message::default();
    ty.message(1, tensor_type);
    let mut v = Message::default();
    v.string(1, name).message(2, ty);
    v
}

/// A `NodeProto`.
fn node(op: &str, name: &str, inputs: &[&str], output: &str, alpha: Option<f32>) -> Message {
    let mut n = Message::default();
    for i in inputs {
        n.string(1, i);
    }
    n.string(2, output).string(3, name).string(4, op);
    if let Some(a) = alpha {
        let mut attr = Message::default();
        // AttributeProto: name, f, type = FLOAT (1).
        attr.string(1, "alpha").float(2, a).int(20, 1);
        n.message(5, attr);
    }
    n
}

/// The ONNX model (serialised `ModelProto`) of an MLP: input `input`
/// `[batch, layers[0].inputs]` → `Gemm` per layer, `activation` between
/// them → output `output` `[batch, last.outputs]`.
pub fn mlp_model(
    layers: &[DenseLayer],
    activation: OnnxActivation,
    input: &str,
    output: &str,
    doc: &str,
) -> Result<Vec<u8>, String> {
    let (Some(first), Some(last)) = (layers.first(), layers.last()) else {
        return Err("an MLP needs at least one layer".into());
    };
    let mut graph = Message::default();
    let mut x = input.to_string();
    for (l, layer) in layers.iter().enumerate() {
        if layer.weight.len() != layer.inputs * layer.outputs || layer.bias.len() != layer.outputs {
            return Err(format!("layer {l}: weight or bias of the wrong size"));
        }
        if l > 0 && layers[l - 1].outputs != layer.inputs {
            return Err(format!(
                "layer {l}: input width does not match the previous output"
            ));
        }
        let (w, b) = (format!("layer{l}.weight"), format!("layer{l}.bias"));
        let last_layer = l + 1 == layers.len();
        let y = if last_layer {
            output.to_string()
        } else {
            format!("layer{l}.linear")
        };
        graph.message(
            1,
            node("Gemm", &format!("gemm{l}"), &[&x, &w, &b], &y, None),
        );
        x = y;
        if !last_layer {
            let a = format!("layer{l}.act");
            let n = match activation {
                OnnxActivation::Elu => node("Elu", &format!("elu{l}"), &[&x], &a, Some(1.0)),
                OnnxActivation::Tanh => node("Tanh", &format!("tanh{l}"), &[&x], &a, None),
            };
            graph.message(1, n);
            x = a;
        }
    }
    graph.string(2, "policy");
    for (l, layer) in layers.iter().enumerate() {
        graph.message(
            5,
            tensor(
                &format!("layer{l}.weight"),
                &[layer.inputs, layer.outputs],
                &layer.weight,
            ),
        );
        graph.message(
            5,
            tensor(&format!("layer{l}.bias"), &[layer.outputs], &layer.bias),
        );
    }
    graph.string(10, doc);
    graph.message(11, value_info(input, first.inputs));
    graph.message(12, value_info(output, last.outputs));
    let mut opset = Message::default();
    opset.string(1, "").int(2, 17);
    let mut model = Message::default();
    model
        .int(1, 8)
        .string(2, "pronk")
        .string(3, env!("CARGO_PKG_VERSION"))
        .message(7, graph)
        .message(8, opset);
    Ok(model.0)
}

/// Fold `(x − mean) / (std + eps)` into `layer` (the first of a policy):
/// `W'ᵢⱼ = Wᵢⱼ / (σᵢ + ε)`, `b'ⱼ = bⱼ − Σᵢ μᵢ W'ᵢⱼ`, so that `x W' + b'`
/// equals the layer applied to the normalised `x`.
pub fn fold_normalizer(layer: &mut DenseLayer, mean: &[f32], std_plus_eps: &[f32]) {
    for i in 0..layer.inputs {
        for j in 0..layer.outputs {
            let w = &mut layer.weight[i * layer.outputs + j];
            *w /= std_plus_eps[i];
            layer.bias[j] -= mean[i] * *w;
        }
    }
}
