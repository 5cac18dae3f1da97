//! Live figures of the running simulation and a small plot of them over time.

use super::figure::figure;
use std::collections::VecDeque;

/// Samples kept for the plot (about ten seconds at 60 frames per second).
const KEEP: usize = 600;

/// The figures of one round of the simulation thread (the frames it advanced for the wall
/// time the window reported).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Dance time at the end of the frame, s.
    pub dance_time_s: f64,
    /// Wall time spent simulating in this round, ms.
    pub sim_ms: f64,
    /// Simulated time advanced in this round, s.
    pub sim_advanced_s: f64,
    /// Wall time the round simulated for (the UI frames' wall time since the last round), s.
    pub wall_dt_s: f64,
    /// Mass points in the cloth.
    pub particles: usize,
    /// Deepest point inside a capsule, m.
    pub max_penetration_m: f64,
    /// Deepest skirt point inside the posed skin (distance to the skin), m.
    pub skin_penetration_m: f64,
    /// Skirt points inside the posed skin.
    pub skin_points_inside: usize,
    /// Strain (length / rest length − 1) of the free skirt's structural springs at the end of
    /// the frame: mean, 99th percentile and largest, 1 (0.01 = 1 %).
    pub strain: [f64; 3],
    /// How many times softer in stretch than the design's fabric the cloth is simulated
    /// (`project::Simulation::stretch_softening`; 1 or less: the fabric itself).
    pub fabric_softened_by: f64,
    /// Cloth energy (kinetic + potential), J.
    pub energy_j: f64,
    /// Pairs of skirt triangles sharing no vertex that cross each other at the end of the
    /// last frame (`project::FrameMetrics::self_intersections`).
    pub self_intersections: usize,
    /// Every position and velocity finite.
    pub finite: bool,
    /// Collision capsules of the avatar (0 before the first frame).
    pub capsules: usize,
    /// How far the skin from the waist down stands outside the capsules at most, at rest, m.
    pub fit_poke_out_m: f64,
    /// Mean gap between that skin and the capsules, m.
    pub fit_mean_gap_m: f64,
}

/// "Capsule fit": the verdict in capitals (in the warning colour unless good), the number of
/// capsules, how far the skin stands out of them and the mean gap.
fn capsule_fit_row(ui: &mut egui::Ui, s: &Sample) {
    let verdict = body_capsules::FitVerdict::of_fit(s.fit_poke_out_m, s.fit_mean_gap_m);
    ui.label("Capsule fit");
    let text = format!(
        "{} ({} capsules, skin {} out, gap {})",
        verdict.as_str().to_uppercase(),
        s.capsules,
        figure(s.fit_poke_out_m * 1e3, 1, "mm"),
        figure(s.fit_mean_gap_m * 1e3, 1, "mm")
    );
    let rich = egui::RichText::new(text).monospace();
    ui.label(match verdict {
        body_capsules::FitVerdict::Good => rich,
        body_capsules::FitVerdict::Loose => rich.color(ui.visuals().warn_fg_color),
        body_capsules::FitVerdict::Unusable => rich.color(ui.visuals().error_fg_color).strong(),
    });
    ui.end_row();
}

/// One figure read off a sample (a plotted series).
type Figure = fn(&Sample) -> f64;

/// Where one UI frame's time went, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UiWork {
    /// The window's own code this frame: the runtime's tick, the panels, the figures.
    pub panels_s: f64,
    /// The 3D paint callback of the frame before: uploads of what changed and the draw calls.
    pub draw_s: f64,
    /// eframe's whole frame before the buffer swap, the frame before: the above, egui's
    /// tessellation and painting (none without eframe, in tests).
    pub cpu_s: Option<f64>,
}

/// The mean split of the recent UI frames, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSplit {
    /// From one frame to the next (1 / frames per second).
    pub interval_s: f64,
    /// The UI's work before the swap but the 3D callback (only the panels without eframe).
    pub ui_s: f64,
    /// The 3D paint callback.
    pub draw_s: f64,
    /// The rest: the buffer swap (where software GL rasterises) and waiting for the next
    /// frame (none without eframe's figure).
    pub swap_wait_s: Option<f64>,
}

/// The recent figures.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    samples: VecDeque<Sample>,
    /// Wall time of the recent UI frames, s (the window draws on its own, at the display's
    /// rate, whatever the simulation costs).
    ui_frames: VecDeque<f64>,
    /// Where the recent UI frames' time went.
    ui_work: VecDeque<UiWork>,
}

impl Stats {
    /// Appends a frame's figures, dropping the oldest beyond the plot window.
    pub fn push(&mut self, s: Sample) {
        if self.samples.len() == KEEP {
            self.samples.pop_front();
        }
        self.samples.push_back(s);
    }

    /// Counts a UI frame of `wall_dt` seconds.
    pub fn ui_frame(&mut self, wall_dt: f64) {
        if self.ui_frames.len() == 60 {
            self.ui_frames.pop_front();
        }
        if wall_dt.is_finite() && wall_dt > 0.0 {
            self.ui_frames.push_back(wall_dt);
        }
    }

    /// Counts where a UI frame's time went.
    pub fn ui_work(&mut self, work: UiWork) {
        if self.ui_work.len() == 60 {
            self.ui_work.pop_front();
        }
        self.ui_work.push_back(work);
    }

    /// The mean split of the recent UI frames (none before the first frames).
    pub fn frame_split(&self) -> Option<FrameSplit> {
        if self.ui_frames.is_empty() || self.ui_work.is_empty() {
            return None;
        }
        let interval_s = self.ui_frames.iter().sum::<f64>() / self.ui_frames.len() as f64;
        let n = self.ui_work.len() as f64;
        let mean = |f: fn(&UiWork) -> f64| self.ui_work.iter().map(f).sum::<f64>() / n;
        let draw_s = mean(|w| w.draw_s);
        let cpu: Vec<f64> = self.ui_work.iter().filter_map(|w| w.cpu_s).collect();
        let (ui_s, swap_wait_s) = if cpu.is_empty() {
            (mean(|w| w.panels_s), None)
        } else {
            let cpu_s = cpu.iter().sum::<f64>() / cpu.len() as f64;
            (
                (cpu_s - draw_s).max(0.0),
                Some((interval_s - cpu_s).max(0.0)),
            )
        };
        Some(FrameSplit {
            interval_s,
            ui_s,
            draw_s,
            swap_wait_s,
        })
    }

    /// Forgets everything (after a rebuild or a seek).
    pub fn clear(&mut self) {
        self.samples.clear();
        self.ui_frames.clear();
        self.ui_work.clear();
    }

    /// The last sample.
    pub fn last(&self) -> Option<&Sample> {
        self.samples.back()
    }

    fn recent(&self, n: usize) -> impl Iterator<Item = &Sample> {
        self.samples.iter().rev().take(n)
    }

    /// UI frames per second over the last second or so.
    pub fn fps(&self) -> f64 {
        let t: f64 = self.ui_frames.iter().sum();
        if t > 0.0 {
            self.ui_frames.len() as f64 / t
        } else {
            0.0
        }
    }

    /// Simulated seconds per wall second spent, over the recent frames (1 = real time).
    pub fn real_time_factor(&self) -> f64 {
        let (sim, wall) = self.recent(60).fold((0.0, 0.0), |(a, w), s| {
            (a + s.sim_advanced_s, w + s.sim_ms * 1e-3)
        });
        if wall > 0.0 { sim / wall } else { 0.0 }
    }

    /// Dance seconds advanced per wall second, over the recent frames: the chosen speed factor
    /// when the simulation keeps up, less when the frame budget cut the dance clock short.
    pub fn dance_clock_rate(&self) -> f64 {
        let (sim, wall) = self.recent(60).fold((0.0, 0.0), |(a, w), s| {
            (a + s.sim_advanced_s, w + s.wall_dt_s)
        });
        if wall > 0.0 { sim / wall } else { 0.0 }
    }

    /// Mean simulation wall time per round of the simulation thread, ms, over the recent ones.
    pub fn sim_ms(&self) -> f64 {
        let (n, ms) = self
            .recent(60)
            .fold((0usize, 0.0), |(n, m), s| (n + 1, m + s.sim_ms));
        if n > 0 { ms / n as f64 } else { 0.0 }
    }

    /// The plotted series of `value`: one run of (simulated time, value) points per stretch of
    /// time that only went forward, so a restart, a seek back or a reset drape starts a new run
    /// instead of a line drawn back across the plot; a non-finite value ends a run and is left
    /// out.
    pub fn runs(&self, value: Figure) -> Vec<Vec<[f64; 2]>> {
        let mut runs: Vec<Vec<[f64; 2]>> = Vec::new();
        let mut current: Vec<[f64; 2]> = Vec::new();
        let mut last_t = f64::NEG_INFINITY;
        for s in &self.samples {
            let (t, v) = (s.dance_time_s, value(s));
            let fits = t.is_finite() && v.is_finite();
            if (!fits || t < last_t) && !current.is_empty() {
                runs.push(std::mem::take(&mut current));
            }
            if fits {
                current.push([t, v]);
            }
            last_t = t;
        }
        if !current.is_empty() {
            runs.push(current);
        }
        runs
    }

    /// Shows the figures and the plot. Every figure goes through [`figure`], so none can widen
    /// the panel.
    pub fn ui(&self, ui: &mut egui::Ui) {
        let last = self.last().copied().unwrap_or_default();
        egui::Grid::new("stats-grid").num_columns(2).show(ui, |ui| {
            let row = |ui: &mut egui::Ui, name: &str, value: String| {
                ui.label(name);
                ui.monospace(value);
                ui.end_row();
            };
            row(ui, "Frames per second", figure(self.fps(), 0, ""));
            if let Some(f) = self.frame_split() {
                let ms = |s: f64| figure(s * 1e3, 1, "");
                let mut split = format!(
                    "{} ms: UI {}, 3D {}",
                    ms(f.interval_s),
                    ms(f.ui_s),
                    ms(f.draw_s)
                );
                if let Some(w) = f.swap_wait_s {
                    split.push_str(&format!(", swap {}", ms(w)));
                }
                row(ui, "UI frame time", split);
            }
            row(ui, "Simulation per frame", figure(self.sim_ms(), 1, "ms"));
            row(
                ui,
                "Real-time factor",
                figure(self.real_time_factor(), 2, "×"),
            );
            row(ui, "Particles", format!("{}", last.particles));
            if last.capsules > 0 {
                capsule_fit_row(ui, &last);
            }
            let depth_mm = last.max_penetration_m * 1e3;
            row(ui, "Deepest into capsules", figure(depth_mm, 1, "mm"));
            let skin_mm = last.skin_penetration_m * 1e3;
            row(
                ui,
                "Deepest into the skin",
                format!(
                    "{} ({} points)",
                    figure(skin_mm, 1, "mm"),
                    last.skin_points_inside
                ),
            );
            let [mean, p99, max] = last.strain.map(|e| e * 100.0);
            row(
                ui,
                "Fabric strain",
                format!(
                    "{} mean, {} p99, {} max",
                    figure(mean, 2, "%"),
                    figure(p99, 2, "%"),
                    figure(max, 2, "%")
                ),
            );
            if last.fabric_softened_by > 1.0 {
                row(
                    ui,
                    "Simulated fabric",
                    format!(
                        "{}× softer than the fabric (explicit integrator's stiffness cap)",
                        figure(last.fabric_softened_by, 0, "")
                    ),
                );
            }
            row(
                ui,
                "Crossing triangle pairs",
                format!("{}", last.self_intersections),
            );
            row(ui, "Energy", figure(last.energy_j, 3, "J"));
            ui.label("State");
            if last.finite {
                ui.monospace("finite");
            } else {
                ui.colored_label(egui::Color32::LIGHT_RED, "NaN/∞: stopped (see the view)");
            }
            ui.end_row();
        });
        let series: [(&str, egui::Color32, Figure); 3] = [
            ("sim ms", egui::Color32::from_rgb(120, 170, 255), |s| {
                s.sim_ms
            }),
            (
                "penetration mm",
                egui::Color32::from_rgb(255, 170, 80),
                |s| s.max_penetration_m * 1e3,
            ),
            ("energy J", egui::Color32::from_rgb(120, 220, 140), |s| {
                s.energy_j
            }),
        ];
        egui_plot::Plot::new("stats-plot")
            .height(110.0)
            .allow_scroll(false)
            .allow_drag(false)
            .allow_zoom(false)
            .legend(egui_plot::Legend::default())
            .show(ui, |p| {
                for (name, color, value) in series {
                    for (k, run) in self.runs(value).into_iter().enumerate() {
                        p.line(egui_plot::Line::new(name, run).color(color).id((name, k)));
                    }
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_time_splits_into_ui_3d_and_swap() {
        let mut s = Stats::default();
        assert_eq!(s.frame_split(), None);
        for _ in 0..80 {
            s.ui_frame(0.040);
            s.ui_work(UiWork {
                panels_s: 0.003,
                draw_s: 0.002,
                cpu_s: Some(0.010),
            });
        }
        let f = s.frame_split().unwrap();
        assert!((f.interval_s - 0.040).abs() < 1e-12);
        assert!((f.draw_s - 0.002).abs() < 1e-12);
        // eframe's 10 ms before the swap less the 3D callback's 2 ms
        assert!((f.ui_s - 0.008).abs() < 1e-12);
        assert!((f.swap_wait_s.unwrap() - 0.030).abs() < 1e-12);
        // without eframe's figure (tests): the panels' own time, no swap
        s.clear();
        s.ui_frame(0.020);
        s.ui_work(UiWork {
            panels_s: 0.004,
            draw_s: 0.0,
            cpu_s: None,
        });
        let f = s.frame_split().unwrap();
        assert!((f.ui_s - 0.004).abs() < 1e-12 && f.swap_wait_s.is_none());
    }

    #[test]
    fn rates_come_from_the_recent_samples() {
        let mut s = Stats::default();
        for i in 0..100 {
            s.ui_frame(1.0 / 30.0);
            s.push(Sample {
                dance_time_s: i as f64 / 60.0,
                sim_ms: 8.0,
                sim_advanced_s: 1.0 / 60.0,
                wall_dt_s: 1.0 / 30.0,
                ..Default::default()
            });
        }
        assert!((s.fps() - 30.0).abs() < 1e-9);
        assert!((s.sim_ms() - 8.0).abs() < 1e-12);
        // 1/60 s simulated in 8 ms: about 2.08x real time
        assert!((s.real_time_factor() - (1.0 / 60.0) / 0.008).abs() < 1e-9);
        // 1/60 s of dance per 1/30 s of wall time: the clock runs at half speed
        assert!((s.dance_clock_rate() - 0.5).abs() < 1e-9);
        for _ in 0..KEEP {
            s.push(Sample::default());
        }
        assert_eq!(s.samples.len(), KEEP);
    }

    #[test]
    fn a_restart_or_a_non_finite_value_starts_a_new_run_of_the_plot() {
        let mut s = Stats::default();
        let energy = |s: &Sample| s.energy_j;
        for (t, e) in [
            (0.0, 1.0),
            (0.5, 2.0),
            (1.0, 3.0),
            (0.0, 1.0),
            (0.5, f64::NAN),
            (1.0, 4.0),
        ] {
            s.push(Sample {
                dance_time_s: t,
                energy_j: e,
                ..Default::default()
            });
        }
        let runs = s.runs(energy);
        assert_eq!(
            runs,
            vec![
                vec![[0.0, 1.0], [0.5, 2.0], [1.0, 3.0]],
                vec![[0.0, 1.0]],
                vec![[1.0, 4.0]],
            ],
            "back in time at the restart, and around the NaN"
        );
        for run in &runs {
            assert!(
                run.windows(2).all(|w| w[1][0] >= w[0][0]),
                "no run goes back"
            );
        }
    }
}
