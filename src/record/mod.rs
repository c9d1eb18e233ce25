//! Run outputs readable by other tools, each written with no dependency:
//! TensorBoard event files; learning curves as PNG (deflate-compressed,
//! lettered in a bitmap font) and SVG, with axes, ticks and legends; a
//! command-grid heatmap as SVG or PNG; MCAP recordings of envs for
//! Foxglove and Rerun (Protobuf or JSON); videos rendered off screen (GIF, PNG frames, or ffmpeg);
//! policies as ONNX models.

pub mod band_plot_svg;
pub mod bitmap_font;
pub mod command_grid_png;
pub mod command_grid_svg;
pub mod deflate;
pub mod foxglove_encoding;
mod foxglove_schemas;
pub mod gif_encoder;
pub mod learning_curve_png;
pub mod mcap_recording;
pub mod onnx_model;
pub mod png_encoder;
mod protobuf_wire;
mod raster_canvas;
pub mod scene_mesh;
pub mod scene_render;
pub mod tensorboard;
pub mod video_file;
pub mod video_recording;

pub use band_plot_svg::{write_band_plot_svg, PlotText};
pub use command_grid_png::write_command_grid_png;
pub use command_grid_svg::{write_command_grid_svg, HeatCell};
pub use foxglove_encoding::Encoding;
pub use learning_curve_png::{write_band_plot, write_learning_curve, Band};
pub use mcap_recording::{Recording, TOPICS};
pub use scene_render::{Frame, SceneRenderer};
pub use tensorboard::EventWriter;
pub use video_recording::VideoRecording;
