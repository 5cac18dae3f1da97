//! How many threads the window's cloth steps on: a setting of the app, kept between sessions
//! with the recent files and the units, not in the project. The count belongs to the computer
//! (its cores, what else runs on it), not to the design: the results are the same bits on any
//! count, so a project carries nothing that depends on it, and a project opened on another
//! computer uses that computer's cores.

use super::scene_host;
use serde::{Deserialize, Serialize};

/// The thread setting of the window's Simulation panel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ClothThreads {
    /// Every core but the one the window draws on (at least one).
    #[default]
    Automatic,
    /// This many threads (kept within 1 and this computer's cores).
    Fixed(usize),
}

impl ClothThreads {
    /// The threads the cloth steps on under this setting, here.
    pub fn count(self) -> usize {
        match self {
            Self::Automatic => scene_host::cloth_threads(),
            Self::Fixed(n) => n.clamp(1, cores()),
        }
    }

    /// The setting's name in the panel.
    pub fn label(self) -> String {
        match self {
            Self::Automatic => format!("All but the window's ({})", self.count()),
            Self::Fixed(1) => "1 thread".to_owned(),
            Self::Fixed(n) => format!("{n} threads"),
        }
    }

    /// The settings offered here: automatic, then 1 to the number of cores.
    pub fn choices() -> Vec<Self> {
        std::iter::once(Self::Automatic)
            .chain((1..=cores()).map(Self::Fixed))
            .collect()
    }
}

/// This computer's cores (at least one).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_leaves_the_window_a_core_and_a_fixed_count_stays_within_the_cores() {
        let n = cores();
        assert_eq!(ClothThreads::Automatic.count(), (n - 1).max(1));
        assert_eq!(ClothThreads::Fixed(0).count(), 1);
        assert_eq!(ClothThreads::Fixed(1).count(), 1);
        assert_eq!(ClothThreads::Fixed(n + 7).count(), n);
        let choices = ClothThreads::choices();
        assert_eq!(choices.len(), n + 1);
        assert_eq!(choices[0], ClothThreads::Automatic);
        assert_eq!(choices[n], ClothThreads::Fixed(n));
        assert_eq!(ClothThreads::Fixed(1).label(), "1 thread");
        assert_eq!(ClothThreads::Fixed(3).label(), "3 threads");
    }
}
