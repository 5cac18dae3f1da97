//! Live figures of the running simulation and a small plot of them over time.

use std::collections::VecDeque;

/// Samples kept for the plot (about ten seconds at 60 frames per second).
const KEEP: usize = 600;

/// One UI frame's figures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Dance time at the end of the frame, s.
    pub dance_time_s: f64,
    /// Wall time spent simulating this UI frame, ms.
    pub sim_ms: f64,
    /// Simulated time advanced this UI frame, s.
    pub sim_advanced_s: f64,
    /// Wall time since the previous UI frame, s.
    pub wall_dt_s: f64,
    /// Mass points in the cloth.
    pub particles: usize,
    /// Deepest point inside a capsule, m.
    pub max_penetration_m: f64,
    /// Cloth energy (kinetic + potential), J.
    pub energy_j: f64,
    /// Every position and velocity finite.
    pub finite: bool,
}

/// The recent figures.
#[derive(Clone, Debug, Default)]
pub struct Stats {
    samples: VecDeque<Sample>,
}

impl Stats {
    /// Appends a frame's figures, dropping the oldest beyond the plot window.
    pub fn push(&mut self, s: Sample) {
        if self.samples.len() == KEEP {
            self.samples.pop_front();
        }
        self.samples.push_back(s);
    }

    /// Forgets everything (after a rebuild or a seek).
    pub fn clear(&mut self) {
        self.samples.clear();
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
        let (n, t) = self
            .recent(60)
            .fold((0usize, 0.0), |(n, t), s| (n + 1, t + s.wall_dt_s));
        if t > 0.0 { n as f64 / t } else { 0.0 }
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

    /// Mean simulation wall time per UI frame, ms, over the recent frames.
    pub fn sim_ms(&self) -> f64 {
        let (n, ms) = self
            .recent(60)
            .fold((0usize, 0.0), |(n, m), s| (n + 1, m + s.sim_ms));
        if n > 0 { ms / n as f64 } else { 0.0 }
    }

    /// Shows the figures and the plot.
    pub fn ui(&self, ui: &mut egui::Ui) {
        let last = self.last().copied().unwrap_or_default();
        egui::Grid::new("stats-grid").num_columns(2).show(ui, |ui| {
            ui.label("Frames per second");
            ui.monospace(format!("{:.0}", self.fps()));
            ui.end_row();
            ui.label("Simulation per frame");
            ui.monospace(format!("{:.1} ms", self.sim_ms()));
            ui.end_row();
            ui.label("Real-time factor");
            ui.monospace(format!("{:.2}×", self.real_time_factor()));
            ui.end_row();
            ui.label("Particles");
            ui.monospace(format!("{}", last.particles));
            ui.end_row();
            ui.label("Deepest penetration");
            ui.monospace(format!("{:.1} mm", last.max_penetration_m * 1e3));
            ui.end_row();
            ui.label("Energy");
            ui.monospace(format!("{:.3} J", last.energy_j));
            ui.end_row();
            ui.label("State");
            if last.finite {
                ui.monospace("finite");
            } else {
                ui.colored_label(
                    egui::Color32::LIGHT_RED,
                    "NaN/inf: reset the drape or lower the step",
                );
            }
            ui.end_row();
        });
        let pts = |f: fn(&Sample) -> f64| -> Vec<[f64; 2]> {
            self.samples
                .iter()
                .map(|s| [s.dance_time_s, f(s)])
                .collect()
        };
        egui_plot::Plot::new("stats-plot")
            .height(110.0)
            .allow_scroll(false)
            .allow_drag(false)
            .allow_zoom(false)
            .legend(egui_plot::Legend::default())
            .show(ui, |p| {
                p.line(egui_plot::Line::new("sim ms", pts(|s| s.sim_ms)));
                p.line(egui_plot::Line::new(
                    "penetration mm",
                    pts(|s| s.max_penetration_m * 1e3),
                ));
                p.line(egui_plot::Line::new("energy J", pts(|s| s.energy_j)));
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_come_from_the_recent_samples() {
        let mut s = Stats::default();
        for i in 0..100 {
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
}
