//! The headless renderer: runs the explorer's egui UI offscreen and renders
//! it through egui-wgpu — the same renderer, the same UI code and the same
//! custom phase-space pipeline as the window — into a texture that is read
//! back as an RGBA image. A software adapter (Mesa lavapipe or llvmpipe) is
//! enough.

use std::time::Instant;

use eframe::egui_wgpu::{self, wgpu};

use crate::app::ExplorerApp;

/// Why headless rendering failed.
#[derive(Debug)]
pub enum HeadlessError {
    /// No graphics adapter could be created.
    NoAdapter(String),
    /// Rendering or reading back failed.
    Render(String),
}

impl std::fmt::Display for HeadlessError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HeadlessError::NoAdapter(e) => write!(
                f,
                "no graphics adapter found ({e}); install a software renderer, e.g. \
                 `apt-get install mesa-vulkan-drivers libvulkan1` (lavapipe) or \
                 `libegl-mesa0 libgl1-mesa-dri` (llvmpipe), or set WGPU_BACKEND=vulkan|gl"
            ),
            HeadlessError::Render(e) => write!(f, "headless rendering failed: {e}"),
        }
    }
}

impl std::error::Error for HeadlessError {}

/// An offscreen egui + wgpu renderer of a fixed size.
pub struct Headless {
    /// The render state (device, queue, egui renderer with the phase-space
    /// pipeline registered).
    pub render_state: egui_wgpu::RenderState,
    ctx: egui::Context,
    size: [u32; 2],
    time: f64,
    texture: wgpu::Texture,
}

/// The wgpu setup: no display, software adapters preferred (deterministic
/// output on machines with a GPU too), backends from `WGPU_BACKEND`.
fn setup() -> egui_wgpu::WgpuSetup {
    let mut create = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    create
        .instance_descriptor
        .backends
        .remove(wgpu::Backends::BROWSER_WEBGPU);
    create.native_adapter_selector = Some(std::sync::Arc::new(|adapters, _surface| {
        let mut all: Vec<&wgpu::Adapter> = adapters.iter().collect();
        all.sort_by_key(|a| {
            let info = a.get_info();
            let device = match info.device_type {
                wgpu::DeviceType::Cpu => 0,
                wgpu::DeviceType::DiscreteGpu => 1,
                _ => 2,
            };
            let backend = match info.backend {
                wgpu::Backend::Vulkan => 0,
                wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
                wgpu::Backend::Gl => 2,
                _ => 3,
            };
            (device, backend)
        });
        all.first()
            .map(|a| (*a).clone())
            .ok_or_else(|| "no adapter for the enabled backends".to_owned())
    }));
    egui_wgpu::WgpuSetup::CreateNew(create)
}

fn target(device: &wgpu::Device, format: wgpu::TextureFormat, size: [u32; 2]) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("eca-viz headless target"),
        size: wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

impl Headless {
    /// Creates the renderer for images of `width × height` pixels (each
    /// 16..=8192), with the options of snapshots and screenshots:
    /// [`egui_wgpu::RendererOptions::PREDICTABLE`] (no dithering, texture
    /// filtering done in the shader, so images do not depend on the adapter).
    pub fn new(width: u32, height: u32) -> Result<Headless, HeadlessError> {
        Headless::with_options(width, height, egui_wgpu::RendererOptions::PREDICTABLE)
    }

    /// The renderer options of the window (eframe's defaults: no MSAA,
    /// dithering, hardware texture filtering). The frame-time benchmark uses
    /// them, so that it measures what the window draws: the predictable
    /// texture filtering of [`Headless::new`] costs four texel loads per
    /// fragment, which a software rasteriser pays on every pixel.
    pub fn window_options() -> egui_wgpu::RendererOptions {
        let native = eframe::NativeOptions::default();
        egui_wgpu::RendererOptions {
            msaa_samples: u32::from(native.multisampling),
            depth_stencil_format: egui_wgpu::depth_format_from_bits(
                native.depth_buffer,
                native.stencil_buffer,
            ),
            dithering: native.dithering,
            ..Default::default()
        }
    }

    /// Creates the renderer with explicit renderer options.
    pub fn with_options(
        width: u32,
        height: u32,
        options: egui_wgpu::RendererOptions,
    ) -> Result<Headless, HeadlessError> {
        if options.msaa_samples > 1 || options.depth_stencil_format.is_some() {
            return Err(HeadlessError::Render(
                "the headless target has one sample and no depth buffer".into(),
            ));
        }
        if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
            return Err(HeadlessError::Render(format!(
                "size {width}x{height} is out of range: allowed 16..=8192 on each side"
            )));
        }
        let setup = setup();
        let config = egui_wgpu::WgpuConfiguration {
            wgpu_setup: setup.clone(),
            ..Default::default()
        };
        let render_state = pollster::block_on(async {
            let instance = setup.new_instance().await;
            egui_wgpu::RenderState::create(&config, &instance, None, options).await
        })
        .map_err(|e| HeadlessError::NoAdapter(e.to_string()))?;
        crate::gpu::register(&render_state);
        let ctx = egui::Context::default();
        ctx.all_styles_mut(|s| {
            s.animation_time = 0.0;
            s.visuals.text_cursor.blink = false;
        });
        let texture = target(
            &render_state.device,
            render_state.target_format,
            [width, height],
        );
        Ok(Headless {
            render_state,
            ctx,
            size: [width, height],
            time: 0.0,
            texture,
        })
    }

    /// The adapter in use, in words.
    pub fn adapter_info(&self) -> String {
        let i = self.render_state.adapter.get_info();
        format!("{} ({:?}, {})", i.name, i.backend, i.driver_info)
    }

    /// Runs one egui pass of `app` advancing the clock by `dt` seconds, and
    /// renders it (waiting for the GPU).
    pub fn frame(&mut self, app: &mut ExplorerApp, dt: f64) -> Result<FrameTiming, HeadlessError> {
        self.frame_with(dt, |ui| app.ui_root(ui))
    }

    /// One frame of any UI (the benchmark's baseline uses a blank one).
    pub fn frame_with(
        &mut self,
        dt: f64,
        mut ui_fn: impl FnMut(&mut egui::Ui),
    ) -> Result<FrameTiming, HeadlessError> {
        self.time += dt;
        let mut input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(self.size[0] as f32, self.size[1] as f32),
            )),
            time: Some(self.time),
            predicted_dt: dt as f32,
            ..Default::default()
        };
        if let Some(v) = input.viewports.get_mut(&egui::ViewportId::ROOT) {
            v.native_pixels_per_point = Some(1.0);
        }
        let t0 = Instant::now();
        let output = self.ctx.run_ui(input, |ui| ui_fn(ui));
        let ui_ms = t0.elapsed().as_secs_f64() * 1e3;
        let (cpu_ms, gpu_ms, load) = self.render(output)?;
        Ok(FrameTiming {
            ui_ms,
            render_cpu_ms: cpu_ms,
            gpu_ms,
            triangles: load.0,
            coverage: load.1,
        })
    }

    /// Tessellates, uploads and renders; returns the CPU time and the time
    /// spent waiting for the GPU (ms), and the rasteriser's load
    /// (triangles, coverage).
    fn render(
        &mut self,
        mut output: egui::FullOutput,
    ) -> Result<(f64, f64, (usize, f64)), HeadlessError> {
        let t0 = Instant::now();
        let rs = &self.render_state;
        let ppp = output.pixels_per_point;
        let mut renderer = rs.renderer.write();
        let mut textures = std::mem::take(&mut output.textures_delta);
        // Sorted, so that the upload order does not depend on hashing.
        let mut set: Vec<_> = textures.set.drain().collect();
        set.sort_by_key(|(id, _)| *id);
        for (id, deltas) in set {
            for delta in &deltas {
                renderer.update_texture(&rs.device, &rs.queue, id, delta);
            }
        }
        let free: Vec<egui::TextureId> = textures.free.drain().collect();
        let jobs = self.ctx.tessellate(output.shapes, ppp);
        let load = raster_load(&jobs, self.size);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: self.size,
            pixels_per_point: ppp,
        };
        let mut encoder = rs
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("eca-viz headless"),
            });
        let user = renderer.update_buffers(&rs.device, &rs.queue, &mut encoder, &jobs, &screen);
        let view = self
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("eca-viz headless"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        resolve_target: None,
                        depth_slice: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    ..Default::default()
                })
                .forget_lifetime();
            renderer.render(&mut pass, &jobs, &screen);
        }
        rs.queue
            .submit(user.into_iter().chain(std::iter::once(encoder.finish())));
        for id in &free {
            renderer.free_texture(id);
        }
        drop(renderer);
        let t1 = Instant::now();
        rs.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| HeadlessError::Render(e.to_string()))?;
        let gpu_ms = t1.elapsed().as_secs_f64() * 1e3;
        Ok(((t1 - t0).as_secs_f64() * 1e3, gpu_ms, load))
    }

    /// Reads the last rendered frame back as an RGBA image.
    pub fn read_image(&self) -> Result<image::RgbaImage, HeadlessError> {
        let rs = &self.render_state;
        let [w, h] = self.size;
        let unpadded = (w * 4) as usize;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize;
        let padded = unpadded.div_ceil(align) * align;
        let buffer = rs.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("eca-viz readback"),
            size: (padded * h as usize) as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = rs
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("eca-viz readback"),
            });
        encoder.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded as u32),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        rs.queue.submit(std::iter::once(encoder.finish()));
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        rs.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| HeadlessError::Render(e.to_string()))?;
        rx.recv()
            .map_err(|e| HeadlessError::Render(e.to_string()))?
            .map_err(|e| HeadlessError::Render(e.to_string()))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| HeadlessError::Render(e.to_string()))?;
        let mut pixels = Vec::with_capacity(unpadded * h as usize);
        for row in data.chunks_exact(padded) {
            pixels.extend_from_slice(&row[..unpadded]);
        }
        drop(data);
        buffer.unmap();
        if matches!(
            rs.target_format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        ) {
            for p in pixels.chunks_exact_mut(4) {
                p.swap(0, 2);
            }
        }
        image::RgbaImage::from_raw(w, h, pixels)
            .ok_or_else(|| HeadlessError::Render("read-back size mismatch".into()))
    }

    /// Renders `app` after `frames` passes (layout settles in two or three)
    /// and returns the image.
    pub fn screenshot(
        &mut self,
        app: &mut ExplorerApp,
        frames: usize,
    ) -> Result<image::RgbaImage, HeadlessError> {
        for _ in 0..frames.max(1) {
            self.frame(app, 1.0 / 60.0)?;
        }
        self.read_image()
    }

    /// Frame-time statistics of `frames` frames of `app` at 60 Hz steps
    /// (each frame: the egui pass, tessellation, rendering and waiting for
    /// the GPU), after `warmup` frames; then the same for a blank egui frame
    /// of the same size (the renderer's floor on this machine).
    pub fn benchmark(
        &mut self,
        app: &mut ExplorerApp,
        warmup: usize,
        frames: usize,
    ) -> Result<Benchmark, HeadlessError> {
        for _ in 0..warmup {
            self.frame(app, 1.0 / 60.0)?;
        }
        let mut total = Vec::with_capacity(frames);
        let mut parts = Vec::with_capacity(frames);
        let cpu0 = process_cpu_ms();
        for _ in 0..frames {
            let t = Instant::now();
            let f = self.frame(app, 1.0 / 60.0)?;
            total.push(t.elapsed().as_secs_f64() * 1e3);
            parts.push(f);
        }
        let process_cpu = cpu0
            .zip(process_cpu_ms())
            .map(|(a, b)| (b - a) / frames.max(1) as f64);
        let mut blank = Vec::with_capacity(frames.min(60));
        for _ in 0..frames.min(60) {
            let t = Instant::now();
            self.frame_with(1.0 / 60.0, |ui| {
                egui::CentralPanel::default().show(ui, |ui| ui.label("blank"));
            })?;
            blank.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let n = parts.len().max(1) as f64;
        Ok(Benchmark {
            total: FrameStats::from_ms(total),
            cpu: FrameStats::from_ms(parts.iter().map(|p| p.ui_ms + p.render_cpu_ms).collect()),
            gpu_mean: parts.iter().map(|p| p.gpu_ms).sum::<f64>() / n,
            triangles_mean: parts.iter().map(|p| p.triangles as f64).sum::<f64>() / n,
            coverage_mean: parts.iter().map(|p| p.coverage).sum::<f64>() / n,
            process_cpu,
            blank: FrameStats::from_ms(blank),
        })
    }
}

/// What the rasteriser is given: the triangles of egui's meshes, and the
/// area they cover (each clipped to its clip rectangle's bounding box) as a
/// multiple of the image's area — the overdraw. A software rasteriser pays
/// per triangle (set-up, binning) and per covered pixel (shading, blending).
pub fn raster_load(jobs: &[egui::ClippedPrimitive], size: [u32; 2]) -> (usize, f64) {
    let mut triangles = 0;
    let mut area = 0.0f64;
    for job in jobs {
        let egui::epaint::Primitive::Mesh(m) = &job.primitive else {
            continue;
        };
        let clip = job.clip_rect;
        triangles += m.indices.len() / 3;
        for t in m.indices.chunks_exact(3) {
            let p = |k: usize| {
                m.vertices
                    .get(t[k] as usize)
                    .map_or(egui::Pos2::ZERO, |v| v.pos)
            };
            let (a, b, c) = (p(0), p(1), p(2));
            let bb = egui::Rect::from_points(&[a, b, c]);
            if !bb.intersects(clip) {
                continue;
            }
            let full = 0.5 * ((b - a).x * (c - a).y - (b - a).y * (c - a).x).abs() as f64;
            // Scale by the part of the bounding box inside the clip.
            let inside = bb.intersect(clip).area() as f64;
            let whole = bb.area() as f64;
            area += if whole > 0.0 {
                full * inside / whole
            } else {
                0.0
            };
        }
    }
    let screen = (size[0] as f64 * size[1] as f64).max(1.0);
    (triangles, area / screen)
}

/// CPU time used by this process so far (ms, all threads), from
/// `/proc/self/stat` (Linux); `None` elsewhere.
pub fn process_cpu_ms() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses): utime and
    // stime are the 12th and 13th, in clock ticks (100 per second on Linux).
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) * 10.0)
}

/// Where one headless frame spent its time (ms).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTiming {
    /// The egui pass: the app's UI, model updates, view drawing.
    pub ui_ms: f64,
    /// Tessellation, uploads, command recording and submission.
    pub render_cpu_ms: f64,
    /// Waiting for the GPU (on a software adapter: rasterisation).
    pub gpu_ms: f64,
    /// Triangles in egui's meshes (the paint callbacks' are not counted).
    pub triangles: usize,
    /// Area covered by those triangles over the image area (overdraw).
    pub coverage: f64,
}

/// The result of [`Headless::benchmark`].
#[derive(Clone, Debug, PartialEq)]
pub struct Benchmark {
    /// Whole frames.
    pub total: FrameStats,
    /// The CPU part of each frame (egui pass + render CPU).
    pub cpu: FrameStats,
    /// Mean wait for the GPU (ms).
    pub gpu_mean: f64,
    /// Mean triangles per frame (egui meshes).
    pub triangles_mean: f64,
    /// Mean coverage (overdraw) per frame.
    pub coverage_mean: f64,
    /// CPU time of the whole process per frame (ms, all threads: the UI and
    /// a software rasteriser's workers), where the OS reports it (Linux).
    /// Unlike wall time it does not grow when other processes load the
    /// machine.
    pub process_cpu: Option<f64>,
    /// Whole frames of a blank egui UI of the same size.
    pub blank: FrameStats,
}

/// Frame times (ms).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameStats {
    /// Frames measured.
    pub frames: usize,
    /// Mean (ms).
    pub mean: f64,
    /// 99th percentile (ms).
    pub p99: f64,
    /// Largest (ms).
    pub max: f64,
}

impl FrameStats {
    /// Statistics of a list of frame times in ms.
    pub fn from_ms(mut t: Vec<f64>) -> FrameStats {
        t.sort_by(f64::total_cmp);
        let n = t.len();
        let mean = if n == 0 {
            0.0
        } else {
            t.iter().sum::<f64>() / n as f64
        };
        let p99 = if n == 0 {
            0.0
        } else {
            t[((n as f64 * 0.99).ceil() as usize).clamp(1, n) - 1]
        };
        FrameStats {
            frames: n,
            mean,
            p99,
            max: t.last().copied().unwrap_or(0.0),
        }
    }
}
