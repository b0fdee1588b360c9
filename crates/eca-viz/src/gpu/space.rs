//! The 3D view's pipelines: depth-tested line segments of a constant screen
//! width, drawn into an offscreen colour + depth target of the view's size,
//! then composited into egui's pass.
//!
//! Drawing offscreen keeps the view independent of whether the host pass
//! (eframe's window, the headless renderer, kittest) has a depth buffer:
//! the segments get their own, cleared every frame. Both pipelines are
//! built once per renderer ([`register_into`]) and live in the renderer's
//! callback resources; a frame sends a [`SpaceCallback`] with the segments
//! (uploaded only when their key changes) and the view matrix.
//!
//! Each segment is one instance, expanded by the vertex shader into a quad
//! `width` pixels wide around the projected segment. Endpoints behind the
//! near plane are moved onto it first, so that a segment through the eye
//! is cut rather than flipped.

use std::sync::Arc;

use eframe::egui_wgpu::{self, wgpu};
use wgpu::util::DeviceExt as _;

use super::{InstanceBuffer, premultiplied_target};

/// One segment as the GPU sees it: endpoints relative to the orbit target
/// (after the z compression, so that `f32` keeps its precision), a
/// premultiplied colour and a width in physical pixels.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Segment {
    /// First endpoint.
    pub a: [f32; 3],
    /// Width in physical pixels.
    pub width: f32,
    /// Second endpoint.
    pub b: [f32; 3],
    /// Unused (alignment).
    pub pad: f32,
    /// RGBA, premultiplied, 0–1.
    pub color: [f32; 4],
}

/// The view's uniforms: the clip-space matrix (column-major), the target's
/// size and the view's origin in physical pixels, and the near plane's `w`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SpaceUniforms {
    /// Clip = matrix · (p, 1), column-major.
    pub matrix: [[f32; 4]; 4],
    /// Target width and height (pixels).
    pub size: [f32; 2],
    /// The view's top-left corner in the framebuffer (pixels).
    pub origin: [f32; 2],
    /// Smallest `w` drawn (the near plane; perspective only).
    pub near_w: f32,
    /// Unused (alignment).
    pub pad: [f32; 3],
}

const LINES: &str = r#"
struct U {
    m: mat4x4<f32>,
    size: vec2<f32>,
    origin: vec2<f32>,
    near_w: f32,
};
@group(0) @binding(0) var<uniform> u: U;

struct Seg {
    @location(0) a: vec3<f32>,
    @location(1) width: f32,
    @location(2) b: vec3<f32>,
    @location(3) color: vec4<f32>,
};

struct Out {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, s: Seg) -> Out {
    var c0 = u.m * vec4<f32>(s.a, 1.0);
    var c1 = u.m * vec4<f32>(s.b, 1.0);
    var out: Out;
    out.color = s.color;
    // Both behind the near plane: nothing.
    if (c0.w < u.near_w && c1.w < u.near_w) {
        out.position = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        return out;
    }
    if (c0.w < u.near_w) {
        c0 = mix(c0, c1, (u.near_w - c0.w) / (c1.w - c0.w));
    }
    if (c1.w < u.near_w) {
        c1 = mix(c1, c0, (u.near_w - c1.w) / (c0.w - c1.w));
    }
    let n0 = c0.xy / c0.w;
    let n1 = c1.xy / c1.w;
    // The segment's direction in pixels, and its normal back in NDC.
    var d = (n1 - n0) * u.size * 0.5;
    let len = length(d);
    if (len < 1e-6) {
        d = vec2<f32>(1.0, 0.0);
    } else {
        d = d / len;
    }
    let normal = vec2<f32>(-d.y, d.x) * s.width / u.size;
    // Quad corners: (end, side) for the two triangles.
    var end = 0u;
    var side = -1.0;
    switch vi {
        case 0u: { end = 0u; side = -1.0; }
        case 1u: { end = 1u; side = -1.0; }
        case 2u: { end = 1u; side = 1.0; }
        case 3u: { end = 0u; side = -1.0; }
        case 4u: { end = 1u; side = 1.0; }
        default: { end = 0u; side = 1.0; }
    }
    var c = c0;
    var n = n0;
    if (end == 1u) {
        c = c1;
        n = n1;
    }
    // Half the width of extension along the segment at each end closes the
    // joints (NDC spans two units per `size` pixels).
    let along = d * s.width / u.size * (f32(end) * 2.0 - 1.0);
    let p = n + normal * side + along;
    out.position = vec4<f32>(p * c.w, c.z, c.w);
    return out;
}

@fragment
fn fs_main(v: Out) -> @location(0) vec4<f32> {
    return v.color;
}
"#;

const COMPOSITE: &str = r#"
struct U {
    m: mat4x4<f32>,
    size: vec2<f32>,
    origin: vec2<f32>,
    near_w: f32,
};
@group(0) @binding(0) var<uniform> u: U;
@group(0) @binding(1) var image: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    // One triangle over the whole viewport.
    let x = f32((vi << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vi & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let q = vec2<i32>(floor(p.xy - u.origin));
    let s = vec2<i32>(u.size);
    if (q.x < 0 || q.y < 0 || q.x >= s.x || q.y >= s.y) {
        return vec4<f32>(0.0);
    }
    return textureLoad(image, q, 0);
}
"#;

const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The target the segments are drawn into.
struct Target {
    size: [u32; 2],
    color: wgpu::TextureView,
    depth: wgpu::TextureView,
    composite: wgpu::BindGroup,
}

/// The pipelines and buffers, stored in the renderer's callback resources.
pub struct SpaceResources {
    format: wgpu::TextureFormat,
    lines: wgpu::RenderPipeline,
    composite: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    lines_group: wgpu::BindGroup,
    composite_layout: wgpu::BindGroupLayout,
    segments: InstanceBuffer<Segment>,
    target: Option<Target>,
}

/// Builds the 3D view's pipelines for `format` into `resources`
/// (idempotent).
pub fn register_into(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    resources: &mut egui_wgpu::CallbackResources,
) {
    if resources.get::<SpaceResources>().is_some() {
        return;
    }
    let uniform_entry = wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let lines_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("eca-viz 3d lines"),
        entries: &[uniform_entry],
    });
    let composite_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("eca-viz 3d composite"),
        entries: &[
            uniform_entry,
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
        ],
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eca-viz 3d lines"),
        source: wgpu::ShaderSource::Wgsl(LINES.into()),
    });
    let attributes = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Float32x4
    ];
    // Attribute 3 (colour) follows the padding float.
    let attributes = [
        attributes[0],
        attributes[1],
        attributes[2],
        wgpu::VertexAttribute {
            offset: 32,
            ..attributes[3]
        },
    ];
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("eca-viz 3d lines"),
        bind_group_layouts: &[Some(&lines_layout)],
        immediate_size: 0,
    });
    let lines = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("eca-viz 3d lines"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Segment>() as u64,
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
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    });
    let cmodule = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eca-viz 3d composite"),
        source: wgpu::ShaderSource::Wgsl(COMPOSITE.into()),
    });
    let clayout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("eca-viz 3d composite"),
        bind_group_layouts: &[Some(&composite_layout)],
        immediate_size: 0,
    });
    let composite = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("eca-viz 3d composite"),
        layout: Some(&clayout),
        vertex: wgpu::VertexState {
            module: &cmodule,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module: &cmodule,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(premultiplied_target(format))],
        }),
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    });
    let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("eca-viz 3d uniforms"),
        contents: bytemuck::bytes_of(&SpaceUniforms::zeroed_identity()),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    let lines_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("eca-viz 3d lines"),
        layout: &lines_layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    resources.insert(SpaceResources {
        format,
        lines,
        composite,
        uniform,
        lines_group,
        composite_layout,
        segments: InstanceBuffer::new(device, "eca-viz 3d segments"),
        target: None,
    });
}

impl SpaceUniforms {
    fn zeroed_identity() -> SpaceUniforms {
        let mut m = [[0.0f32; 4]; 4];
        for (k, row) in m.iter_mut().enumerate() {
            row[k] = 1.0;
        }
        SpaceUniforms {
            matrix: m,
            size: [1.0, 1.0],
            origin: [0.0, 0.0],
            near_w: 0.0,
            pad: [0.0; 3],
        }
    }
}

fn make_target(device: &wgpu::Device, res: &SpaceResources, size: [u32; 2]) -> Target {
    let extent = wgpu::Extent3d {
        width: size[0],
        height: size[1],
        depth_or_array_layers: 1,
    };
    let texture = |format, usage, label| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    let color = texture(
        res.format,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        "eca-viz 3d colour",
    );
    let depth = texture(
        DEPTH,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
        "eca-viz 3d depth",
    );
    let composite = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("eca-viz 3d composite"),
        layout: &res.composite_layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: res.uniform.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&color),
            },
        ],
    });
    Target {
        size,
        color,
        depth,
        composite,
    }
}

/// Registers the pipelines with an egui-wgpu render state.
pub fn register(rs: &egui_wgpu::RenderState) {
    let mut renderer = rs.renderer.write();
    register_into(
        &rs.device,
        rs.target_format,
        &mut renderer.callback_resources,
    );
}

/// The per-frame paint callback of the 3D view.
pub struct SpaceCallback {
    /// The segments (shared with the view's cache; uploaded only when `key`
    /// changes).
    pub segments: Arc<Vec<Segment>>,
    /// Identifies the segment data ([`super::upload_key`]).
    pub key: u64,
    /// The view matrix and near plane (size and origin are filled in from
    /// `rect`).
    pub uniforms: SpaceUniforms,
    /// The view's rectangle (points).
    pub rect: egui::Rect,
}

/// The view's rectangle in physical pixels: its origin (negative for a
/// view that starts off screen) and size, rounded as egui-wgpu rounds the
/// callback's viewport. The whole rectangle is drawn; the composite shows
/// the part on screen.
pub fn pixel_rect(rect: egui::Rect, pixels_per_point: f32) -> ([f32; 2], [u32; 2]) {
    let x0 = (rect.min.x * pixels_per_point).round();
    let y0 = (rect.min.y * pixels_per_point).round();
    let x1 = (rect.max.x * pixels_per_point).round();
    let y1 = (rect.max.y * pixels_per_point).round();
    (
        [x0, y0],
        [((x1 - x0).max(1.0)) as u32, ((y1 - y0).max(1.0)) as u32],
    )
}

impl egui_wgpu::CallbackTrait for SpaceCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get_mut::<SpaceResources>() else {
            return Vec::new();
        };
        let (origin, size) = pixel_rect(self.rect, screen.pixels_per_point);
        let limit = device.limits().max_texture_dimension_2d;
        let size = [size[0].min(limit), size[1].min(limit)];
        let mut u = self.uniforms;
        u.size = [size[0] as f32, size[1] as f32];
        u.origin = origin;
        queue.write_buffer(&res.uniform, 0, bytemuck::bytes_of(&u));
        res.segments.upload(device, queue, self.key, &self.segments);
        if res.target.as_ref().map(|t| t.size) != Some(size) {
            res.target = Some(make_target(device, res, size));
        }
        let Some(target) = res.target.as_ref() else {
            return Vec::new();
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("eca-viz 3d"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth,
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
        pass.set_pipeline(&res.lines);
        pass.set_bind_group(0, &res.lines_group, &[]);
        res.segments.draw(&mut pass, 6);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(res) = resources.get::<SpaceResources>() else {
            return;
        };
        let Some(target) = res.target.as_ref() else {
            return;
        };
        pass.set_pipeline(&res.composite);
        pass.set_bind_group(0, &target.composite, &[]);
        pass.draw(0..3, 0..1);
    }
}
