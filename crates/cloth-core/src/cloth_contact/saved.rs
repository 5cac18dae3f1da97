//! The contact's moving state, kept in a [`crate::SolverSnapshot`] and put back by
//! [`crate::Solver::restore`]: the candidates with their sides, the points' windows, the grid
//! as refitted and the untangling's regions. Stepping on from it gives what stepping on from
//! the moment it was taken gave, bit for bit: the candidates' order is the order they are
//! projected in, and their sides (what keeps a pass-through undone) are history, not geometry.
//!
//! Not kept: the contact mesh (the solver's own, which does not change while the cloth moves)
//! and the scratch every refresh or check overwrites before reading.

use super::{ClothContact, untangle::Untangle};

/// A copy of a [`ClothContact`]'s moving state, for the contact mesh it was taken with.
#[derive(Clone, Debug)]
pub(crate) struct SavedContact {
    /// Triangles and edges of the contact mesh it was taken with (a restore into another
    /// mesh starts the contact afresh instead).
    triangles: usize,
    edges: usize,
    /// The state; its mesh and scratch left empty.
    state: ClothContact,
}

impl SavedContact {
    /// Heap bytes it holds (what a cache counts against its budget).
    pub(crate) fn bytes(&self) -> usize {
        self.state.heap_bytes()
    }
}

impl ClothContact {
    /// A copy of the moving state (allocates it).
    pub(crate) fn save(&self) -> SavedContact {
        // every field named: a field added later must be sorted into state or scratch here
        let ClothContact {
            triangles,
            edges,
            broad,
            vf,
            ee,
            gone_vf: _,
            gone_ee: _,
            old_vf: _,
            old_ee: _,
            window_lo,
            window_hi,
            travel: _,
            moved: _,
            collected,
            collected_thickness,
            inv_mass,
            before: _,
            untangle,
            timing,
            width: _,
        } = self;
        SavedContact {
            triangles: triangles.len(),
            edges: edges.len(),
            state: ClothContact {
                broad: broad.clone(),
                vf: vf.clone(),
                ee: ee.clone(),
                window_lo: window_lo.clone(),
                window_hi: window_hi.clone(),
                collected: *collected,
                collected_thickness: *collected_thickness,
                inv_mass: inv_mass.clone(),
                untangle: untangle.save(),
                timing: *timing,
                ..ClothContact::default()
            },
        }
    }

    /// Puts the moving state of `saved` back (the mesh and scratch buffers stay; the
    /// candidates and grid are copied into this contact's buffers). A state saved with
    /// another contact mesh is not put back: the contact starts afresh, as a new one would.
    /// The timings over the solver's life go on; the counts of now are the saved ones.
    pub(crate) fn restore(&mut self, saved: &SavedContact) {
        if saved.triangles != self.triangles.len() || saved.edges != self.edges.len() {
            self.forget();
            return;
        }
        let ClothContact {
            triangles: _,
            edges: _,
            broad,
            vf,
            ee,
            gone_vf: _,
            gone_ee: _,
            old_vf: _,
            old_ee: _,
            window_lo,
            window_hi,
            travel: _,
            moved: _,
            collected,
            collected_thickness,
            inv_mass,
            before: _,
            untangle,
            timing,
            width: _,
        } = &saved.state;
        self.broad.clone_from(broad);
        self.vf.clone_from(vf);
        self.ee.clone_from(ee);
        self.window_lo.clone_from(window_lo);
        self.window_hi.clone_from(window_hi);
        self.collected = *collected;
        self.collected_thickness = *collected_thickness;
        self.inv_mass.clone_from(inv_mass);
        self.untangle.restore(untangle);
        self.timing.vertex_face = timing.vertex_face;
        self.timing.edge_edge = timing.edge_edge;
        self.timing.tangled_pairs = timing.tangled_pairs;
    }

    /// Drops the moving state: the next refresh collects every candidate with fresh sides and
    /// the next frame checks for tangles, as in a new contact (the buffers are kept).
    pub(crate) fn forget(&mut self) {
        self.vf.clear();
        self.ee.clear();
        self.collected = false;
        self.untangle.restore(&Untangle::default());
    }

    /// Heap bytes of its buffers.
    fn heap_bytes(&self) -> usize {
        fn of<T>(v: &[T]) -> usize {
            std::mem::size_of_val(v)
        }
        of(&self.triangles)
            + of(&self.edges)
            + self.broad.heap_bytes()
            + self.vf.heap_bytes()
            + self.ee.heap_bytes()
            + of(&self.window_lo)
            + of(&self.window_hi)
            + of(&self.inv_mass)
            + self.untangle.heap_bytes()
    }
}
