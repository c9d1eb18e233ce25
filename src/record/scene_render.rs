//! Off-screen frames through wgpu (`shaders/scene_render.wgsl`): the
//! terrain and one robot per tile, each tile seen by its own camera, into
//! an RGBA texture read back to the host. Runs headless on a hardware GPU
//! or on lavapipe; needs no window or display.

use wgpu::util::DeviceExt;

use super::scene_mesh::{Camera, Vertex};

/// Background (sky) colour, 0–1 (an entry of the GIF palette).
const SKY: wgpu::Color = wgpu::Color {
    r: 0.6,
    g: 0.8,
    b: 1.0,
    a: 1.0,
};
const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Samples per pixel (4× multisampling, which WebGPU guarantees).
const SAMPLES: u32 = 4;

/// One rendered frame: `[height][width]` RGB pixels, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// `3 · width · height` bytes.
    pub rgb: Vec<u8>,
}

/// The GPU side of frame rendering: device, pipeline, the terrain's
/// vertices (uploaded once) and the off-screen targets.
pub struct SceneRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    /// The multisampled target, resolved into `colour`.
    msaa: wgpu::Texture,
    colour: wgpu::Texture,
    depth: wgpu::Texture,
    readback: wgpu::Buffer,
    terrain: wgpu::Buffer,
    terrain_vertices: u32,
    tile: [u32; 2],
    columns: u32,
    tiles: u32,
    /// The adapter's name, e.g. `llvmpipe (LLVM 15.0.7, 256 bits)`.
    pub adapter: String,
}

/// A Vulkan adapter: a discrete GPU, else an integrated one, else
/// lavapipe.
fn adapter() -> Result<wgpu::Adapter, String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::VULKAN));
    let rank = |a: &wgpu::Adapter| match a.get_info().device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::Cpu => 2,
        _ => 3,
    };
    adapters
        .into_iter()
        .filter(|a| rank(a) < 3)
        .min_by_key(rank)
        .ok_or_else(|| {
            "rendering video needs a Vulkan adapter: a GPU, or lavapipe \
             (apt-get install mesa-vulkan-drivers); none was found"
                .to_string()
        })
}

fn texture(
    device: &wgpu::Device,
    size: [u32; 2],
    format: wgpu::TextureFormat,
    samples: u32,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: match samples {
            1 => wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            _ => wgpu::TextureUsages::RENDER_ATTACHMENT,
        },
        view_formats: &[],
    })
}

/// Bytes per row of the read-back buffer (wgpu wants multiples of 256).
fn padded_row(width: u32) -> u32 {
    (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

fn pipeline(device: &wgpu::Device) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("scene_render.wgsl"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: None,
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: None,
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("scene"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &attributes,
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: SAMPLES,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(COLOUR_FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    (pipeline, layout)
}

/// The shader, embedded at build time.
pub const SHADER: &str = include_str!("../../shaders/scene_render.wgsl");

impl SceneRenderer {
    /// A renderer of `tiles` views of `tile` = [width, height] pixels
    /// each, laid out in rows of at most ⌈√tiles⌉, over the terrain's
    /// `terrain` vertices.
    pub fn new(tile: [u32; 2], tiles: usize, terrain: &[Vertex]) -> Result<Self, String> {
        if tiles == 0 || tile[0] == 0 || tile[1] == 0 {
            return Err("a video needs at least one view of at least one pixel".into());
        }
        let adapter = adapter()?;
        let name = adapter.get_info().name;
        let (device, queue) = pollster::block_on(adapter.request_device(&Default::default()))
            .map_err(|e| format!("{name}: cannot open a device for rendering: {e}"))?;
        let columns = (tiles as f64).sqrt().ceil() as u32;
        let rows = (tiles as u32).div_ceil(columns);
        let size = [tile[0] * columns, tile[1] * rows];
        let (pipeline, layout) = pipeline(&device);
        let terrain_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("terrain"),
            contents: bytemuck::cast_slice(terrain),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded_row(size[0]) * size[1]) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Self {
            msaa: texture(&device, size, COLOUR_FORMAT, SAMPLES),
            colour: texture(&device, size, COLOUR_FORMAT, 1),
            depth: texture(&device, size, DEPTH_FORMAT, SAMPLES),
            device,
            queue,
            pipeline,
            layout,
            readback,
            terrain: terrain_buffer,
            terrain_vertices: terrain.len() as u32,
            tile,
            columns,
            tiles: tiles as u32,
            adapter: name,
        })
    }

    /// The frame's size in pixels, [width, height].
    pub fn size(&self) -> [u32; 2] {
        let rows = self.tiles.div_ceil(self.columns);
        [self.tile[0] * self.columns, self.tile[1] * rows]
    }

    /// The pixel at which tile `k` starts, [x, y].
    pub fn tile_origin(&self, k: usize) -> [u32; 2] {
        let k = k as u32;
        [
            (k % self.columns) * self.tile[0],
            (k / self.columns) * self.tile[1],
        ]
    }

    /// Render one frame: tile k shows the terrain and `views[k].1`
    /// through `views[k].0` (`views.len()` = the renderer's tiles).
    pub fn render(&self, views: &[(Camera, Vec<Vertex>)]) -> Result<Frame, String> {
        if views.len() != self.tiles as usize {
            return Err(format!(
                "{} views for a renderer of {} tiles",
                views.len(),
                self.tiles
            ));
        }
        let cameras: Vec<[f32; 20]> = views
            .iter()
            .map(|(c, _)| {
                let mut m = [0.0f32; 20];
                m[..16].copy_from_slice(&c.view_proj().to_cols_array());
                m[16..19].copy_from_slice(&c.eye.to_array());
                m
            })
            .collect();
        let camera_buffer = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("cameras"),
                contents: bytemuck::cast_slice(&cameras),
                usage: wgpu::BufferUsages::STORAGE,
            });
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut ranges = Vec::new();
        for (_, v) in views {
            let start = vertices.len() as u32;
            vertices.extend_from_slice(v);
            ranges.push(start..vertices.len() as u32);
        }
        vertices.push(Vertex::default()); // a buffer may not be empty
        let robots = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("robots"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            });
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera_buffer.as_entire_binding(),
            }],
        });
        let msaa_view = self.msaa.create_view(&Default::default());
        let colour_view = self.colour.create_view(&Default::default());
        let depth_view = self.depth.create_view(&Default::default());
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &msaa_view,
                    depth_slice: None,
                    resolve_target: Some(&colour_view),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(SKY),
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            for (k, range) in ranges.into_iter().enumerate() {
                let [x, y] = self.tile_origin(k);
                let [w, h] = self.tile;
                pass.set_viewport(x as f32, y as f32, w as f32, h as f32, 0.0, 1.0);
                pass.set_scissor_rect(x, y, w, h);
                let instance = k as u32..k as u32 + 1;
                pass.set_vertex_buffer(0, self.terrain.slice(..));
                pass.draw(0..self.terrain_vertices, instance.clone());
                pass.set_vertex_buffer(0, robots.slice(..));
                pass.draw(range, instance);
            }
        }
        let [width, height] = self.size();
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.colour,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row(width)),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        self.read_back(width, height)
    }

    /// Copy the read-back buffer's RGBA rows into an RGB frame.
    fn read_back(&self, width: u32, height: u32) -> Result<Frame, String> {
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("{}: rendering did not finish: {e}", self.adapter))?;
        rx.recv()
            .map_err(|e| e.to_string())?
            .map_err(|e| format!("{}: cannot read the frame back: {e}", self.adapter))?;
        let row = padded_row(width) as usize;
        let mut rgb = Vec::with_capacity(3 * (width * height) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| format!("{}: cannot read the frame back: {e}", self.adapter))?;
            for y in 0..height as usize {
                for px in data[y * row..y * row + 4 * width as usize].chunks(4) {
                    rgb.extend_from_slice(&px[..3]);
                }
            }
        }
        self.readback.unmap();
        Ok(Frame { width, height, rgb })
    }
}
