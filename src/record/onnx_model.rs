//! ONNX models written directly in protobuf's wire format from ONNX's
//! published schema (`onnx.proto`, IR version 8, opset 17): Burn has no
//! ONNX writer. Only what pronk's actors need: float tensors as
//! initialisers, `Gemm`, `Elu` and `Tanh` nodes, `GRU` and `LSTM` layers
//! with their states as explicit inputs and outputs, a symbolic batch
//! dimension, and for MAPPO's shared actor `Mul`/`Add` (the normaliser),
//! `Gather`/`Reshape` (agent rows) and `LayerNormalization`.

use super::protobuf_wire::Message;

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

/// ONNX's `TensorProto.DataType.INT64`.
const INT64: i64 = 7;

/// Which recurrent cell a [`RnnLayer`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RnnCell {
    /// ONNX `GRU`, gates update `z`, reset `r`, new `h`, with
    /// `linear_before_reset = 1` (as Burn's and PyTorch's GRU).
    Gru,
    /// ONNX `LSTM`, gates input `i`, output `o`, forget `f`, cell `c`; no
    /// peepholes.
    Lstm,
}

impl RnnCell {
    /// Gates per layer.
    pub fn gates(self) -> usize {
        match self {
            RnnCell::Gru => 3,
            RnnCell::Lstm => 4,
        }
    }
}

/// A recurrent layer in ONNX's layout (gates `G` in the cell's order):
/// `w` `[G·H, inputs]`, `r` `[G·H, H]` row-major, `b` `[2·G·H]` (input then
/// recurrent biases).
#[derive(Clone, Debug)]
pub struct RnnLayer {
    /// GRU or LSTM.
    pub cell: RnnCell,
    /// Input width.
    pub inputs: usize,
    /// Hidden width `H`.
    pub hidden: usize,
    /// Input weights `[G·H · inputs]`.
    pub w: Vec<f32>,
    /// Recurrent weights `[G·H · H]`.
    pub r: Vec<f32>,
    /// Biases `[2·G·H]`.
    pub b: Vec<f32>,
}

/// A dimension of a graph input or output.
#[derive(Clone, Copy)]
enum Dim {
    Batch,
    /// A multi-agent actor's rows: `batch × agents`.
    Rows,
    Fixed(usize),
}

/// An ONNX graph being built: nodes, initialisers, inputs and outputs.
#[derive(Default)]
struct Graph {
    nodes: Vec<Message>,
    inits: Vec<Message>,
    inputs: Vec<Message>,
    outputs: Vec<Message>,
}

/// An attribute value.
enum Attr {
    Float(f32),
    Int(i64),
}

impl Graph {
    fn floats(&mut self, name: &str, dims: &[usize], data: &[f32]) {
        let raw: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.init(name, dims, FLOAT, &raw);
    }

    fn ints(&mut self, name: &str, data: &[i64]) {
        let raw: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.init(name, &[data.len()], INT64, &raw);
    }

    /// A `TensorProto` initialiser.
    fn init(&mut self, name: &str, dims: &[usize], ty: i64, raw: &[u8]) {
        let mut m = Message::default();
        for d in dims {
            m.int(1, *d as i64);
        }
        m.int(2, ty).string(8, name).bytes(9, raw);
        self.inits.push(m);
    }

    /// A `NodeProto`.
    fn node(&mut self, op: &str, inputs: &[&str], outputs: &[&str], attrs: &[(&str, Attr)]) {
        let mut n = Message::default();
        for i in inputs {
            n.string(1, i);
        }
        for o in outputs {
            n.string(2, o);
        }
        n.string(3, &format!("{op}{}", self.nodes.len()))
            .string(4, op);
        for (name, a) in attrs {
            let mut attr = Message::default();
            attr.string(1, name);
            match a {
                // AttributeProto: f (2) with type FLOAT (1), i (3) with INT (2).
                Attr::Float(f) => attr.float(2, *f).int(20, 1),
                Attr::Int(i) => attr.int(3, *i).int(20, 2),
            };
            n.message(5, attr);
        }
        self.nodes.push(n);
    }

    /// A `ValueInfoProto` of a float tensor of `dims`.
    fn value_info(name: &str, dims: &[Dim]) -> Message {
        let mut shape = Message::default();
        for d in dims {
            let mut dim = Message::default();
            match d {
                Dim::Batch => dim.string(2, "batch"),
                Dim::Rows => dim.string(2, "batch_x_agents"),
                Dim::Fixed(w) => dim.int(1, *w as i64),
            };
            shape.message(1, dim);
        }
        let mut tensor_type = Message::default();
        tensor_type.int(1, FLOAT).message(2, shape);
        let mut ty = Message::default();
        ty.message(1, tensor_type);
        let mut v = Message::default();
        v.string(1, name).message(2, ty);
        v
    }

    fn input(&mut self, name: &str, dims: &[Dim]) {
        self.inputs.push(Self::value_info(name, dims));
    }

    fn output(&mut self, name: &str, dims: &[Dim]) {
        self.outputs.push(Self::value_info(name, dims));
    }

    /// Dense layers from `x` with `activation` between them, the last one
    /// writing `output`; initialisers and values named `{prefix}{l}.…`.
    fn mlp(
        &mut self,
        prefix: &str,
        layers: &[DenseLayer],
        activation: OnnxActivation,
        x: &str,
        output: &str,
    ) -> Result<(), String> {
        let mut x = x.to_string();
        for (l, layer) in layers.iter().enumerate() {
            if layer.weight.len() != layer.inputs * layer.outputs
                || layer.bias.len() != layer.outputs
            {
                return Err(format!("layer {l}: weight or bias of the wrong size"));
            }
            if l > 0 && layers[l - 1].outputs != layer.inputs {
                return Err(format!(
                    "layer {l}: input width does not match the previous output"
                ));
            }
            let (w, b) = (format!("{prefix}{l}.weight"), format!("{prefix}{l}.bias"));
            self.floats(&w, &[layer.inputs, layer.outputs], &layer.weight);
            self.floats(&b, &[layer.outputs], &layer.bias);
            let last = l + 1 == layers.len();
            let y = if last {
                output.to_string()
            } else {
                format!("{prefix}{l}.linear")
            };
            self.node("Gemm", &[&x, &w, &b], &[&y], &[]);
            x = y;
            if !last {
                let a = format!("{prefix}{l}.act");
                match activation {
                    OnnxActivation::Elu => {
                        self.node("Elu", &[&x], &[&a], &[("alpha", Attr::Float(1.0))])
                    }
                    OnnxActivation::Tanh => self.node("Tanh", &[&x], &[&a], &[]),
                }
                x = a;
            }
        }
        Ok(())
    }

    /// Stacked GRU or LSTM layers on one step of `x` `[rows, D]` → `y`
    /// `[rows, H]`; layer `l`'s state is explicit, `h{l}_in` → `h{l}_out`
    /// (and `c{l}_in` → `c{l}_out`), `[1, rows, H]`.
    fn rnn_stack(&mut self, rnns: &[RnnLayer], x: &str, y: &str, rows: Dim) -> Result<(), String> {
        self.ints("axes0", &[0]);
        self.ints("axes1", &[1]);
        self.node("Unsqueeze", &[x, "axes0"], &["rnn0.x"], &[]);
        let mut x = "rnn0.x".to_string();
        for (l, rnn) in rnns.iter().enumerate() {
            let (h, k) = (rnn.hidden, rnn.cell.gates());
            if rnn.w.len() != k * h * rnn.inputs
                || rnn.r.len() != k * h * h
                || rnn.b.len() != 2 * k * h
            {
                return Err(format!("recurrent layer {l}: weights of the wrong size"));
            }
            let (w, r, b) = (
                format!("rnn{l}.W"),
                format!("rnn{l}.R"),
                format!("rnn{l}.B"),
            );
            self.floats(&w, &[1, k * h, rnn.inputs], &rnn.w);
            self.floats(&r, &[1, k * h, h], &rnn.r);
            self.floats(&b, &[1, 2 * k * h], &rnn.b);
            let state = [Dim::Fixed(1), rows, Dim::Fixed(h)];
            let (h_in, h_out, out) = (format!("h{l}_in"), format!("h{l}_out"), format!("rnn{l}.y"));
            self.input(&h_in, &state);
            let size = ("hidden_size", Attr::Int(h as i64));
            match rnn.cell {
                RnnCell::Gru => self.node(
                    "GRU",
                    &[&x, &w, &r, &b, "", &h_in],
                    &[&out, &h_out],
                    &[size, ("linear_before_reset", Attr::Int(1))],
                ),
                RnnCell::Lstm => {
                    let (c_in, c_out) = (format!("c{l}_in"), format!("c{l}_out"));
                    self.input(&c_in, &state);
                    self.node(
                        "LSTM",
                        &[&x, &w, &r, &b, "", &h_in, &c_in],
                        &[&out, &h_out, &c_out],
                        &[size],
                    );
                    self.output(&c_out, &state);
                }
            }
            self.output(&h_out, &state);
            // Y [1, 1, rows, H] → the next layer's X [1, rows, H].
            let next = format!("rnn{}.x", l + 1);
            self.node("Squeeze", &[&out, "axes1"], &[&next], &[]);
            x = next;
        }
        self.node("Squeeze", &[&x, "axes0"], &[y], &[]);
        Ok(())
    }

    /// `LayerNormalization` over the last axis of `x` into `y`.
    fn layer_norm(&mut self, name: &str, norm: &LayerNormSpec, x: &str, y: &str) {
        let (g, b) = (format!("{name}.gamma"), format!("{name}.beta"));
        self.floats(&g, &[norm.gamma.len()], &norm.gamma);
        self.floats(&b, &[norm.beta.len()], &norm.beta);
        self.node(
            "LayerNormalization",
            &[x, &g, &b],
            &[y],
            &[
                ("axis", Attr::Int(-1)),
                ("epsilon", Attr::Float(norm.epsilon)),
            ],
        );
    }

    /// The serialised `ModelProto` (IR 8, opset 17).
    fn finish(self, doc: &str) -> Vec<u8> {
        let mut graph = Message::default();
        for n in self.nodes {
            graph.message(1, n);
        }
        graph.string(2, "policy");
        for t in self.inits {
            graph.message(5, t);
        }
        graph.string(10, doc);
        for i in self.inputs {
            graph.message(11, i);
        }
        for o in self.outputs {
            graph.message(12, o);
        }
        let mut opset = Message::default();
        opset.string(1, "").int(2, 17);
        let mut model = Message::default();
        model
            .int(1, 8)
            .string(2, "pronk")
            .string(3, env!("CARGO_PKG_VERSION"))
            .message(7, graph)
            .message(8, opset);
        model.0
    }
}

fn first_last(layers: &[DenseLayer]) -> Result<(&DenseLayer, &DenseLayer), String> {
    match (layers.first(), layers.last()) {
        (Some(f), Some(l)) => Ok((f, l)),
        _ => Err("an MLP needs at least one layer".into()),
    }
}

/// The ONNX model (serialised `ModelProto`) of an MLP: input `input`
/// `[batch, layers[0].inputs]` → `Gemm` per layer, `activation` between
/// them → output `output` `[batch, last.outputs]`; with `squash` a `Tanh`
/// on the output (SAC's deployed `tanh(μ(s))`, the last layer cut to the
/// mean's outputs).
pub fn mlp_model(
    layers: &[DenseLayer],
    activation: OnnxActivation,
    squash: bool,
    input: &str,
    output: &str,
    doc: &str,
) -> Result<Vec<u8>, String> {
    let (first, last) = first_last(layers)?;
    let mut g = Graph::default();
    g.input(input, &[Dim::Batch, Dim::Fixed(first.inputs)]);
    if squash {
        g.mlp("layer", layers, activation, input, "mean")?;
        g.node("Tanh", &["mean"], &[output], &[]);
    } else {
        g.mlp("layer", layers, activation, input, output)?;
    }
    g.output(output, &[Dim::Batch, Dim::Fixed(last.outputs)]);
    Ok(g.finish(doc))
}

/// The ONNX model of rsl_rl's recurrent actor: stacked GRU or LSTM layers
/// on one step of `input` `[batch, D]`, then the MLP → `output`. Layer
/// `l`'s state is explicit: `h{l}_in` → `h{l}_out` (and for an LSTM its
/// cell, `c{l}_in` → `c{l}_out`), each `[1, batch, H]`, zeros at an
/// episode's start.
pub fn rnn_mlp_model(
    rnns: &[RnnLayer],
    layers: &[DenseLayer],
    activation: OnnxActivation,
    input: &str,
    output: &str,
    doc: &str,
) -> Result<Vec<u8>, String> {
    let (_, last) = first_last(layers)?;
    let Some(r0) = rnns.first() else {
        return Err("a recurrent actor needs at least one recurrent layer".into());
    };
    let mut g = Graph::default();
    g.input(input, &[Dim::Batch, Dim::Fixed(r0.inputs)]);
    g.rnn_stack(rnns, input, "features", Dim::Batch)?;
    g.mlp("layer", layers, activation, "features", output)?;
    g.output(output, &[Dim::Batch, Dim::Fixed(last.outputs)]);
    Ok(g.finish(doc))
}

/// The first `keep` outputs of `layer` (e.g. a Gaussian head's mean).
pub fn first_outputs(layer: &DenseLayer, keep: usize) -> DenseLayer {
    DenseLayer {
        inputs: layer.inputs,
        outputs: keep,
        weight: layer
            .weight
            .chunks(layer.outputs)
            .flat_map(|row| row[..keep].to_vec())
            .collect(),
        bias: layer.bias[..keep].to_vec(),
    }
}

/// A policy whose body reads `[x_t, z]`: the frame `x_t` (input columns
/// `frame`) and a latent `z` that an MLP computes from other input columns
/// (`latent_columns`): Margolis' teacher (`z = g_d(d_t)`) and student
/// (`ẑ = h_a(x_[t−h:t−1])`).
#[derive(Clone, Debug)]
pub struct LatentPolicy {
    /// Width of the model's input.
    pub width: usize,
    /// The input columns of `x_t`.
    pub frame: Vec<i64>,
    /// The input columns the latent MLP reads.
    pub latent_columns: Vec<i64>,
    /// The latent MLP (linear output).
    pub latent: Vec<DenseLayer>,
    /// The latent MLP's activation between layers.
    pub latent_activation: OnnxActivation,
    /// The body, on `[x_t, z]`.
    pub body: Vec<DenseLayer>,
    /// The body's activation between layers.
    pub activation: OnnxActivation,
}

/// The ONNX model of a [`LatentPolicy`]: input `input` `[batch, width]`
/// → `Gather` of the latent's and the frame's columns → latent MLP →
/// `Concat [x_t, z]` → body → `output`.
pub fn latent_policy_model(
    p: &LatentPolicy,
    input: &str,
    output: &str,
    doc: &str,
) -> Result<Vec<u8>, String> {
    let (_, last) = first_last(&p.body)?;
    let mut g = Graph::default();
    g.input(input, &[Dim::Batch, Dim::Fixed(p.width)]);
    for (name, cols) in [("frame", &p.frame), ("latent_in", &p.latent_columns)] {
        if cols.iter().any(|c| *c < 0 || *c as usize >= p.width) {
            return Err(format!("{name} columns outside the input's {}", p.width));
        }
        g.ints(&format!("{name}.columns"), cols);
        let idx = format!("{name}.columns");
        g.node("Gather", &[input, &idx], &[name], &[("axis", Attr::Int(1))]);
    }
    g.mlp("latent", &p.latent, p.latent_activation, "latent_in", "z")?;
    g.node(
        "Concat",
        &["frame", "z"],
        &["body_in"],
        &[("axis", Attr::Int(1))],
    );
    g.mlp("body", &p.body, p.activation, "body_in", output)?;
    g.output(output, &[Dim::Batch, Dim::Fixed(last.outputs)]);
    Ok(g.finish(doc))
}

/// A layer norm's scale, shift and epsilon (`[width]` each).
#[derive(Clone, Debug)]
pub struct LayerNormSpec {
    /// γ.
    pub gamma: Vec<f32>,
    /// β (zeros where the norm has none).
    pub beta: Vec<f32>,
    /// Added to the variance.
    pub epsilon: f32,
}

/// MAPPO's shared actor (MASQ, and MAPPO's reference `R_Actor`), for
/// `agents` agents of `agent_width` observations each: per agent a row of
/// the observation's columns `row_columns[i]` (its own block, or its own
/// then the others'), layer norm, the MLP base with ELU after every layer,
/// the optional recurrent layers, layer norm, the output layer; the rows'
/// action means side by side.
#[derive(Clone, Debug)]
pub struct MappoActor {
    /// Agents.
    pub agents: usize,
    /// The observation's columns each agent's row reads, `[agents][row]`.
    pub row_columns: Vec<Vec<i64>>,
    /// The observation normaliser as `x · scale + shift` per column
    /// (`[agents · agent_width]`; ones and zeros for none).
    pub scale: Vec<f32>,
    /// See `scale`.
    pub shift: Vec<f32>,
    /// Layer norm of a row.
    pub norm_in: LayerNormSpec,
    /// The MLP base.
    pub body: Vec<DenseLayer>,
    /// The base's activation between its layers (ELU follows its last).
    pub activation: OnnxActivation,
    /// Recurrent layers after the base (empty for none).
    pub rnns: Vec<RnnLayer>,
    /// Layer norm before the output layer.
    pub norm_out: LayerNormSpec,
    /// Features → one agent's action mean.
    pub head: DenseLayer,
}

/// The ONNX model of a [`MappoActor`]: input `input` `[batch, agents · D]`
/// → output `output` `[batch, agents · k]` (agent `i`'s `k` means at
/// `i · k`); recurrent states `[1, batch_x_agents, H]`, row `b · agents +
/// i` agent `i` of env `b`.
pub fn mappo_model(
    a: &MappoActor,
    input: &str,
    output: &str,
    doc: &str,
) -> Result<Vec<u8>, String> {
    let width = a.scale.len();
    let row = a.row_columns.first().map_or(0, |r| r.len());
    if a.shift.len() != width || a.row_columns.len() != a.agents {
        return Err("a MAPPO actor's normaliser or rows do not match its agents".into());
    }
    let mut g = Graph::default();
    g.input(input, &[Dim::Batch, Dim::Fixed(width)]);
    g.floats("obs.scale", &[width], &a.scale);
    g.floats("obs.shift", &[width], &a.shift);
    g.node("Mul", &[input, "obs.scale"], &["obs.scaled"], &[]);
    g.node(
        "Add",
        &["obs.scaled", "obs.shift"],
        &["obs.normalized"],
        &[],
    );
    let cols: Vec<i64> = a.row_columns.concat();
    let raw: Vec<u8> = cols.iter().flat_map(|v| v.to_le_bytes()).collect();
    g.init("rows.columns", &[a.agents, row], INT64, &raw);
    g.node(
        "Gather",
        &["obs.normalized", "rows.columns"],
        &["rows.3d"],
        &[("axis", Attr::Int(1))],
    );
    g.ints("rows.shape", &[-1, row as i64]);
    g.node("Reshape", &["rows.3d", "rows.shape"], &["rows"], &[]);
    g.layer_norm("norm_in", &a.norm_in, "rows", "rows.normed");
    g.mlp("base", &a.body, a.activation, "rows.normed", "base.linear")?;
    g.node(
        "Elu",
        &["base.linear"],
        &["base"],
        &[("alpha", Attr::Float(1.0))],
    );
    let features = if a.rnns.is_empty() {
        "base"
    } else {
        g.rnn_stack(&a.rnns, "base", "memory", Dim::Rows)?;
        "memory"
    };
    g.layer_norm("norm_out", &a.norm_out, features, "features");
    g.mlp(
        "head",
        std::slice::from_ref(&a.head),
        OnnxActivation::Elu,
        "features",
        "agent_means",
    )?;
    g.ints("actions.shape", &[-1, (a.agents * a.head.outputs) as i64]);
    g.node("Reshape", &["agent_means", "actions.shape"], &[output], &[]);
    g.output(output, &[Dim::Batch, Dim::Fixed(a.agents * a.head.outputs)]);
    Ok(g.finish(doc))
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
