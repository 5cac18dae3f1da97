//! The viewport inside the egui window: input to the orbit camera, and an egui paint callback that
//! draws the three-d scene on eframe's own glow context.

use super::camera::OrbitCamera;
use super::frame::FrameView;
use super::renderer::Renderer;
use eframe::egui_glow;
use eframe::glow::{self, HasContext as _};
use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;
use three_d::{RenderTarget, ScissorBox, Viewport};

thread_local! {
    // three-d's context is not Send while paint callbacks must be: the GPU state lives on the
    // painting thread and is created on the first paint.
    static RENDERER: RefCell<Option<Renderer>> = const { RefCell::new(None) };
}

/// Wall time of the last paint callback (upload of what changed and the three-d draw calls;
/// with software GL most of the rasterising happens later, at the buffer swap), ns.
static LAST_DRAW_NS: AtomicU64 = AtomicU64::new(0);

/// Wall time of the last 3D paint callback, s (0 before the first).
pub fn last_draw_s() -> f64 {
    LAST_DRAW_NS.load(Ordering::Relaxed) as f64 * 1e-9
}

/// What the user did to the camera this frame (for repaint decisions).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ViewportInput {
    /// The camera moved.
    pub camera_changed: bool,
}

/// Applies drag (orbit), right/middle drag (pan) and scroll or pinch (zoom) over `response`.
pub fn handle_input(
    ui: &egui::Ui,
    response: &egui::Response,
    camera: &mut OrbitCamera,
) -> ViewportInput {
    let before = *camera;
    if response.dragged_by(egui::PointerButton::Primary) {
        let d = response.drag_delta();
        camera.orbit(d.x, d.y);
    }
    if response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
    {
        let d = response.drag_delta();
        camera.pan(d.x, d.y, response.rect.height());
    }
    if response.hovered() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        if scroll != 0.0 {
            camera.zoom(scroll);
        }
        if zoom != 1.0 {
            camera.distance = (camera.distance / zoom).clamp(0.3, 20.0);
        }
    }
    ViewportInput {
        camera_changed: *camera != before,
    }
}

/// Queues the three-d drawing of `frame` into `rect`.
pub fn paint(ui: &egui::Ui, rect: egui::Rect, frame: Arc<FrameView>, camera: OrbitCamera) {
    let callback = egui_glow::CallbackFn::new(move |info, painter| {
        let start = Instant::now();
        RENDERER.with(|cell| {
            let mut slot = cell.borrow_mut();
            if slot.is_none() {
                match three_d::Context::from_gl_context(painter.gl().clone()) {
                    Ok(ctx) => *slot = Some(Renderer::new(ctx)),
                    Err(e) => {
                        eprintln!("hula-cad: the 3D view is unavailable: {e}");
                        return;
                    }
                }
            }
            let Some(renderer) = slot.as_mut() else {
                return;
            };
            // SAFETY: plain GL state change on eframe's current context; egui sets what it needs.
            unsafe { painter.gl().disable(glow::FRAMEBUFFER_SRGB) };
            renderer.sync_shared(&frame);
            let vp = info.viewport_in_pixels();
            let clip = info.clip_rect_in_pixels();
            let viewport = Viewport {
                x: vp.left_px,
                y: vp.from_bottom_px,
                width: vp.width_px.max(1) as u32,
                height: vp.height_px.max(1) as u32,
            };
            let scissor = ScissorBox {
                x: clip.left_px,
                y: clip.from_bottom_px,
                width: clip.width_px.max(0) as u32,
                height: clip.height_px.max(0) as u32,
            };
            let [sw, sh] = info.screen_size_px;
            let ctx = renderer.context().clone();
            let target = match painter.intermediate_fbo() {
                Some(fbo) => RenderTarget::from_framebuffer(&ctx, sw, sh, fbo),
                None => RenderTarget::screen(&ctx, sw, sh),
            };
            let cam = Renderer::camera(&camera, viewport);
            renderer.draw(&target, scissor, &cam, &frame);
            // Hand egui's framebuffer back without deleting it.
            let _ = target.into_framebuffer();
        });
        let ns = u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX);
        LAST_DRAW_NS.store(ns, Ordering::Relaxed);
    });
    // Clipped to `rect`: the callback clears its clip rectangle, which must not cover the
    // toolbar above the view.
    ui.painter_at(rect).add(egui::PaintCallback {
        rect,
        callback: Arc::new(callback),
    });
}
