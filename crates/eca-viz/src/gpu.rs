//! GPU resources: the instanced pipeline that draws phase-space cells
//! (paper Fig. 7) inside egui through an `egui_wgpu` paint callback.
//!
//! The pipeline is built once per renderer ([`register`]) and lives in the
//! renderer's callback resources; each frame the view sends a small
//! [`CellsCallback`] holding the instances (shared, uploaded only when they
//! change) and the view transform. Each instance is one parallelogram — four
//! corners and a colour — drawn as two triangles. The window (eframe), the
//! headless renderer and the kittest harness all go through [`register`], so
//! they draw the same thing.

use std::sync::Arc;

pub mod space;

use eframe::egui_wgpu::{self, wgpu};
use wgpu::util::DeviceExt as _;

/// One phase-space parallelogram as the GPU sees it: corners relative to
/// the view centre (so that `f32` keeps its precision at any zoom) and a
/// premultiplied gamma-space colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CellInstance {
    /// Corners `(u, s)` around the parallelogram, minus the view centre.
    pub corners: [[f32; 2]; 4],
    /// RGBA, premultiplied, 0–1.
    pub color: [f32; 4],
}

/// Maps instance coordinates to normalised device coordinates of the
/// callback's viewport: `ndc = p · scale + offset`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Transform {
    /// Scale per axis.
    pub scale: [f32; 2],
    /// Offset per axis.
    pub offset: [f32; 2],
}

const SHADER: &str = r#"
struct Uniforms {
    scale: vec2<f32>,
    offset: vec2<f32>,
};
@group(0) @binding(0) var<uniform> uni: Uniforms;

struct Instance {
    @location(0) c0: vec2<f32>,
    @location(1) c1: vec2<f32>,
    @location(2) c2: vec2<f32>,
    @location(3) c3: vec2<f32>,
    @location(4) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: Instance) -> VertexOut {
    // Two triangles: (c0, c1, c2) and (c0, c2, c3).
    var p = inst.c3;
    switch vi {
        case 0u, 3u: { p = inst.c0; }
        case 1u: { p = inst.c1; }
        case 2u, 4u: { p = inst.c2; }
        default: { p = inst.c3; }
    }
    var out: VertexOut;
    out.position = vec4<f32>(p * uni.scale + uni.offset, 0.0, 1.0);
    out.color = inst.color;
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    return v.color;
}
"#;

/// The pipeline and buffers, stored in the renderer's callback resources.
pub struct CellsResources {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    instances: InstanceBuffer<CellInstance>,
}

/// A vertex buffer of instances, grown to the next power of two as needed
/// and written only when the data's key changes. Keys come from
/// [`upload_key`], so that two apps drawing with one renderer (whose
/// callback resources they share) never take each other's data for their
/// own.
pub(crate) struct InstanceBuffer<T> {
    label: &'static str,
    buffer: wgpu::Buffer,
    capacity: u64,
    count: u32,
    uploaded: Option<u64>,
    item: std::marker::PhantomData<T>,
}

impl<T: bytemuck::Pod> InstanceBuffer<T> {
    /// An empty buffer with room for 1024 instances.
    pub(crate) fn new(device: &wgpu::Device, label: &'static str) -> Self {
        let capacity = 1024;
        InstanceBuffer {
            label,
            buffer: Self::create(device, label, capacity),
            capacity,
            count: 0,
            uploaded: None,
            item: std::marker::PhantomData,
        }
    }

    fn create(device: &wgpu::Device, label: &'static str, capacity: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: capacity * std::mem::size_of::<T>() as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Makes `items` (identified by `key`) the buffer's content, writing
    /// them only when `key` differs from the last upload's.
    pub(crate) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        key: u64,
        items: &[T],
    ) {
        if self.uploaded == Some(key) {
            return;
        }
        let n = items.len() as u64;
        if n > self.capacity {
            self.capacity = n.next_power_of_two();
            self.buffer = Self::create(device, self.label, self.capacity);
        }
        if n > 0 {
            queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(items));
        }
        self.count = n as u32;
        self.uploaded = Some(key);
    }

    /// Draws `vertices` vertices per instance, if there are instances.
    pub(crate) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, vertices: u32) {
        if self.count > 0 {
            pass.set_vertex_buffer(0, self.buffer.slice(..));
            pass.draw(0..vertices, 0..self.count);
        }
    }
}

/// A key for an [`InstanceBuffer`] upload, unique in the process.
pub fn upload_key() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// The colour target of the explorer's pipelines: `format`, premultiplied
/// alpha blending (egui's own).
pub(crate) fn premultiplied_target(format: wgpu::TextureFormat) -> wgpu::ColorTargetState {
    wgpu::ColorTargetState {
        format,
        blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
        write_mask: wgpu::ColorWrites::ALL,
    }
}

/// Builds the pipeline for `format` into `resources` (idempotent).
pub fn register_into(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    resources: &mut egui_wgpu::CallbackResources,
) {
    if resources.get::<CellsResources>().is_some() {
        return;
    }
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eca-viz cells"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("eca-viz cells uniforms"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("eca-viz cells"),
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
    });
    let attributes = wgpu::vertex_attr_array![
        0 => Float32x2, 1 => Float32x2, 2 => Float32x2, 3 => Float32x2, 4 => Float32x4
    ];
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("eca-viz cells"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<CellInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &attributes,
            })],
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(premultiplied_target(format))],
        }),
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    });
    let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("eca-viz cells uniforms"),
        contents: bytemuck::bytes_of(&Transform {
            scale: [1.0, 1.0],
            offset: [0.0, 0.0],
        }),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("eca-viz cells uniforms"),
        layout: &bgl,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    resources.insert(CellsResources {
        pipeline,
        uniform,
        bind_group,
        instances: InstanceBuffer::new(device, "eca-viz cell instances"),
    });
}

/// Registers the pipelines (phase-space cells, [`space`]) with an
/// egui-wgpu render state (eframe's or the headless renderer's).
pub fn register(rs: &egui_wgpu::RenderState) {
    let mut renderer = rs.renderer.write();
    register_into(
        &rs.device,
        rs.target_format,
        &mut renderer.callback_resources,
    );
    space::register_into(
        &rs.device,
        rs.target_format,
        &mut renderer.callback_resources,
    );
}

/// The per-frame paint callback of the phase-space view.
pub struct CellsCallback {
    /// The instances (shared with the view's cache; uploaded only when
    /// `key` changes).
    pub instances: Arc<Vec<CellInstance>>,
    /// Identifies the instance data ([`upload_key`]).
    pub key: u64,
    /// The view transform.
    pub transform: Transform,
}

impl egui_wgpu::CallbackTrait for CellsCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get_mut::<CellsResources>() else {
            return Vec::new();
        };
        queue.write_buffer(&res.uniform, 0, bytemuck::bytes_of(&self.transform));
        res.instances
            .upload(device, queue, self.key, &self.instances);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(res) = resources.get::<CellsResources>() else {
            return;
        };
        if res.instances.count == 0 {
            return;
        }
        pass.set_pipeline(&res.pipeline);
        pass.set_bind_group(0, &res.bind_group, &[]);
        res.instances.draw(pass, 6);
    }
}
