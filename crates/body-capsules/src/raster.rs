//! A small software rasteriser for checking pictures: orthographic projection, z-buffer,
//! Lambert shading. Used by the examples and docs to draw the avatar without a GPU.

use glam::Vec3;

/// An orthographic view: screen right and up directions; depth is towards the viewer.
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// Unit screen-right direction in the world.
    pub right: Vec3,
    /// Unit screen-up direction in the world.
    pub up: Vec3,
}

impl View {
    /// Looking at the front of a +Z-facing avatar (its left on the screen's right).
    pub const FRONT: View = View {
        right: Vec3::X,
        up: Vec3::Y,
    };
    /// Looking at the avatar's left side (its front on the screen's right).
    pub const SIDE: View = View {
        right: Vec3::Z,
        up: Vec3::Y,
    };
    /// Unit direction towards the viewer.
    pub fn toward_viewer(&self) -> Vec3 {
        self.right.cross(self.up)
    }
    /// Screen coordinates (m) and depth towards the viewer.
    pub fn project(&self, p: Vec3) -> (f32, f32, f32) {
        (
            p.dot(self.right),
            p.dot(self.up),
            p.dot(self.toward_viewer()),
        )
    }
}

/// An RGB image with a depth buffer, mapping a world-space window to pixels.
#[derive(Clone, Debug)]
pub struct Raster {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// RGB bytes, row-major from the top.
    pub rgb: Vec<u8>,
    depth: Vec<f32>,
    /// Screen-space window: (min x, min y) in metres and metres per pixel.
    origin: (f32, f32),
    scale: f32,
}

impl Raster {
    /// A raster of `width` pixels showing the screen-space window `x0..x1` by `y0..y1` (m),
    /// filled with `background`.
    pub fn new(width: usize, x0: f32, x1: f32, y0: f32, y1: f32, background: [u8; 3]) -> Self {
        let scale = (x1 - x0) / width as f32;
        let height = ((y1 - y0) / scale).ceil() as usize;
        Self {
            width,
            height,
            rgb: background
                .iter()
                .copied()
                .cycle()
                .take(width * height * 3)
                .collect(),
            depth: vec![f32::NEG_INFINITY; width * height],
            origin: (x0, y0),
            scale,
        }
    }

    /// Pixel coordinates (x right, y down) of a screen point.
    pub fn to_pixel(&self, sx: f32, sy: f32) -> (f32, f32) {
        (
            (sx - self.origin.0) / self.scale,
            self.height as f32 - (sy - self.origin.1) / self.scale,
        )
    }

    /// Draws a triangle mesh seen through `view`, coloured `colour` (linear 0..1) and shaded by
    /// a light from the viewer's upper left.
    pub fn draw_mesh(
        &mut self,
        view: &View,
        positions: &[Vec3],
        normals: &[Vec3],
        indices: &[u32],
        colour: [f32; 3],
    ) {
        let light = (view.toward_viewer() * 0.8 + view.up * 0.45 - view.right * 0.35).normalize();
        let proj: Vec<(f32, f32, f32)> = positions
            .iter()
            .map(|p| {
                let (x, y, z) = view.project(*p);
                let (px, py) = self.to_pixel(x, y);
                (px, py, z)
            })
            .collect();
        for tri in indices.chunks_exact(3) {
            let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
            let (pa, pb, pc) = (proj[a], proj[b], proj[c]);
            let area = (pb.0 - pa.0) * (pc.1 - pa.1) - (pb.1 - pa.1) * (pc.0 - pa.0);
            if area.abs() < 1e-9 {
                continue;
            }
            let minx = pa.0.min(pb.0).min(pc.0).floor().max(0.0) as usize;
            let maxx = (pa.0.max(pb.0).max(pc.0).ceil() as usize).min(self.width.saturating_sub(1));
            let miny = pa.1.min(pb.1).min(pc.1).floor().max(0.0) as usize;
            let maxy =
                (pa.1.max(pb.1).max(pc.1).ceil() as usize).min(self.height.saturating_sub(1));
            for y in miny..=maxy {
                for x in minx..=maxx {
                    let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
                    let w0 = ((pb.0 - fx) * (pc.1 - fy) - (pb.1 - fy) * (pc.0 - fx)) / area;
                    let w1 = ((pc.0 - fx) * (pa.1 - fy) - (pc.1 - fy) * (pa.0 - fx)) / area;
                    let w2 = 1.0 - w0 - w1;
                    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                        continue;
                    }
                    let z = w0 * pa.2 + w1 * pb.2 + w2 * pc.2;
                    let k = y * self.width + x;
                    if z <= self.depth[k] {
                        continue;
                    }
                    self.depth[k] = z;
                    let n =
                        (normals[a] * w0 + normals[b] * w1 + normals[c] * w2).normalize_or_zero();
                    let lambert = n.dot(light).max(0.0);
                    let shade = 0.25 + 0.75 * lambert;
                    for (dst, c) in self.rgb[k * 3..k * 3 + 3].iter_mut().zip(colour) {
                        let lin = (c * shade).clamp(0.0, 1.0);
                        *dst = (lin.powf(1.0 / 2.2) * 255.0) as u8;
                    }
                }
            }
        }
    }
}
