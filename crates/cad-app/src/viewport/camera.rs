//! The orbit camera: a point the camera looks at, a direction (yaw, pitch) and a distance.
//!
//! Pure math on glam values so the input handling can be tested without a GPU; the renderer turns
//! it into a three-d camera each frame.

use glam::Vec3;

/// A named view direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewPreset {
    /// Looking at the dancer's front (the camera on +Z).
    Front,
    /// Looking at the dancer's left side (the camera on +X).
    Side,
    /// Looking at the dancer's back (the camera on -Z).
    Back,
    /// From the front, a little to the dancer's left and from above: the window's start view.
    ThreeQuarter,
}

impl ViewPreset {
    /// Every preset, in the order the command line lists them.
    pub const ALL: [ViewPreset; 4] = [Self::Front, Self::Side, Self::Back, Self::ThreeQuarter];

    /// The name on the command line (`hula-cad render --view`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Front => "front",
            Self::Side => "side",
            Self::Back => "back",
            Self::ThreeQuarter => "three-quarter",
        }
    }

    /// Yaw and pitch of the view, rad (see [`OrbitCamera`]).
    fn direction(self) -> (f32, f32) {
        match self {
            Self::Front => (0.0, PRESET_PITCH),
            Self::Side => (std::f32::consts::FRAC_PI_2, PRESET_PITCH),
            Self::Back => (std::f32::consts::PI, PRESET_PITCH),
            Self::ThreeQuarter => (START_YAW, START_PITCH),
        }
    }
}

/// An orbit camera around a target point. Y is up, the dancer faces +Z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point looked at, m.
    pub target: Vec3,
    /// Rotation about the vertical axis, rad (0 = camera on +Z, in front of the dancer).
    pub yaw: f32,
    /// Elevation above the horizontal, rad (positive = looking down).
    pub pitch: f32,
    /// Distance from the target, m.
    pub distance: f32,
    /// Vertical field of view, rad.
    pub fov_y: f32,
}

/// Closest and farthest the camera may get, m.
const DISTANCE_RANGE: (f32, f32) = (0.3, 20.0);
/// Pitch limit, rad (just short of straight up or down, where the up vector degenerates).
const PITCH_LIMIT: f32 = 1.5;
/// Yaw and pitch of the start view, rad: a three-quarter view slightly from above.
const START_YAW: f32 = 0.35;
const START_PITCH: f32 = 0.12;
/// Pitch of the front, side and back views, rad (nearly level).
const PRESET_PITCH: f32 = 0.05;

impl Default for OrbitCamera {
    /// Framing a standing dancer of about 1.7 m from the front, slightly from above.
    fn default() -> Self {
        Self {
            target: Vec3::new(0.0, 0.85, 0.0),
            yaw: START_YAW,
            pitch: START_PITCH,
            distance: 3.3,
            fov_y: 0.7,
        }
    }
}

impl OrbitCamera {
    /// Camera position, m.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(cp * sy, sp, cp * cy)
    }

    /// Unit vector from the camera towards the target.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye()).normalize()
    }

    /// Unit vector to the right of the view, horizontal.
    pub fn right(&self) -> Vec3 {
        self.forward().cross(Vec3::Y).normalize()
    }

    /// Orbits by a mouse drag of `dx`, `dy` logical pixels (0.01 rad per pixel).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.01;
        self.pitch = (self.pitch + dy * 0.01).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Zooms by a scroll of `delta` logical pixels (positive = closer), multiplicatively.
    pub fn zoom(&mut self, delta: f32) {
        let factor = (-delta * 0.002).exp();
        self.distance = (self.distance * factor).clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
    }

    /// Pans the target in the view plane by a drag of `dx`, `dy` logical pixels in a viewport
    /// `height_px` pixels high, so that the point under the cursor stays under it.
    pub fn pan(&mut self, dx: f32, dy: f32, height_px: f32) {
        let metres_per_px = 2.0 * self.distance * (self.fov_y * 0.5).tan() / height_px.max(1.0);
        let up = self.right().cross(self.forward());
        self.target += (-dx * self.right() + dy * up) * metres_per_px;
    }

    /// The default view direction, aimed at the middle of the box `min`–`max` (m) from far
    /// enough that the whole box fits a viewport of `aspect` = width / height, with a margin.
    pub fn framing(min: Vec3, max: Vec3, aspect: f32) -> Self {
        let mut c = Self {
            target: (min + max) * 0.5,
            ..Self::default()
        };
        let half = (max - min) * 0.5;
        let half_h = half.y.max(half.x.max(half.z) / aspect.max(0.1));
        let d = half_h / (c.fov_y * 0.5).tan() * 1.12 + half.x.max(half.z);
        c.distance = d.clamp(DISTANCE_RANGE.0, DISTANCE_RANGE.1);
        c
    }

    /// Looks from one of the named directions, keeping target and distance.
    pub fn set_preset(&mut self, preset: ViewPreset) {
        (self.yaw, self.pitch) = preset.direction();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_view_looks_along_minus_z() {
        let mut c = OrbitCamera::default();
        c.set_preset(ViewPreset::Front);
        let f = c.forward();
        assert!(f.z < -0.99, "{f}");
        c.set_preset(ViewPreset::Side);
        assert!(c.forward().x < -0.99);
        c.set_preset(ViewPreset::Back);
        assert!(c.forward().z > 0.99);
    }

    #[test]
    fn three_quarter_is_the_start_view_and_names_are_distinct() {
        let mut c = OrbitCamera::framing(Vec3::ZERO, Vec3::new(0.4, 1.7, 0.3), 1.3);
        let start = c;
        c.set_preset(ViewPreset::Back);
        c.set_preset(ViewPreset::ThreeQuarter);
        assert_eq!(c, start);
        let mut names: Vec<_> = ViewPreset::ALL.iter().map(|p| p.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), ViewPreset::ALL.len());
    }

    #[test]
    fn zoom_and_pitch_are_clamped_and_distance_preserved_by_orbit() {
        let mut c = OrbitCamera::default();
        let d = c.distance;
        c.orbit(100.0, 20.0);
        assert!((c.eye().distance(c.target) - d).abs() < 1e-4);
        c.orbit(0.0, 1.0e5);
        assert!(c.pitch <= PITCH_LIMIT);
        c.zoom(1.0e6);
        assert_eq!(c.distance, DISTANCE_RANGE.0);
        c.zoom(-1.0e6);
        assert_eq!(c.distance, DISTANCE_RANGE.1);
    }

    #[test]
    fn framing_centres_the_box_and_fits_it() {
        let c = OrbitCamera::framing(Vec3::new(-0.3, 0.0, -0.2), Vec3::new(0.3, 1.7, 0.2), 1.0);
        assert!((c.target - Vec3::new(0.0, 0.85, 0.0)).length() < 1e-6);
        // the box's half height is seen within the half field of view
        let half_angle = (0.85f32 / (c.distance - 0.3)).atan();
        assert!(
            half_angle < c.fov_y * 0.5,
            "{half_angle} vs {}",
            c.fov_y * 0.5
        );
    }

    #[test]
    fn pan_moves_target_sideways() {
        let mut c = OrbitCamera::default();
        c.set_preset(ViewPreset::Front);
        let t0 = c.target;
        c.pan(-100.0, 0.0, 800.0);
        // dragging left moves the scene left, i.e. the target to the right (+X from the front)
        assert!(c.target.x > t0.x + 0.05 && (c.target.y - t0.y).abs() < 1e-5);
    }
}
