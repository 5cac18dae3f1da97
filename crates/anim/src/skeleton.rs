//! Skeletons: joints with parents, rest transforms and inverse bind matrices.

use glam::Mat4;
use serde::{Deserialize, Serialize};

use crate::error::AnimError;
use crate::transform::Transform;

/// One joint of a skeleton.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// The joint's name; EMPTY when the source has none (use [`Skeleton::label`] for a printable
    /// "#index" form).
    pub name: String,
    /// Index of the parent joint in the same skeleton, `None` for a root joint.
    pub parent: Option<usize>,
    /// Rest (bind-time node) local transform relative to the parent joint's frame (m).
    pub rest: Transform,
    /// Inverse bind matrix: scene space at bind time → joint space (identity when not given).
    pub inverse_bind: Mat4,
}

/// A skeleton. Joint indices are the order given at construction, which for glTF is the skin's
/// `joints` array, so a mesh's `JOINTS_0` values index [`Skeleton::joints`] directly.
///
/// World (scene-space) transforms are `world[j] = world[parent] * pre[j] * local[j]`
/// (`world[parent]` = identity for a root), where `pre[j]` is the fixed product of transforms of
/// non-joint nodes between the parent joint (or the scene root) and joint `j`, e.g. a root node
/// holding a Z-up → Y-up matrix. Evaluation runs in a parents-first order kept inside.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Skeleton {
    /// The joints, in skin order.
    pub joints: Vec<Joint>,
    /// Parents-first evaluation order (a permutation of `0..joints.len()`).
    order: Vec<usize>,
    /// Fixed transform of the non-joint nodes between each joint and its parent joint / the scene.
    pre: Vec<Mat4>,
}

impl Skeleton {
    /// Builds a skeleton with no extra non-joint transforms (`pre` = identity).
    pub fn new(joints: Vec<Joint>) -> Result<Self, AnimError> {
        let n = joints.len();
        Self::with_pre_transforms(joints, vec![Mat4::IDENTITY; n])
    }

    /// Builds a skeleton where `pre[j]` is the fixed transform between joint `j`'s parent joint
    /// frame (or scene space for a root) and `j`'s own parent frame.
    pub fn with_pre_transforms(joints: Vec<Joint>, pre: Vec<Mat4>) -> Result<Self, AnimError> {
        let n = joints.len();
        if pre.len() != n {
            return Err(AnimError::Skeleton(format!(
                "{} pre-transforms for {} joints",
                pre.len(),
                n
            )));
        }
        for (i, j) in joints.iter().enumerate() {
            if let Some(p) = j.parent {
                if p >= n {
                    return Err(AnimError::Skeleton(format!(
                        "joint {i} has parent {p}, out of range (only {n} joints)"
                    )));
                }
            }
            if !j.inverse_bind.is_finite() || !j.rest.to_mat4().is_finite() {
                return Err(AnimError::Skeleton(format!(
                    "joint {i} has a non-finite matrix"
                )));
            }
        }
        // Parents-first order by depth (stable), detecting cycles.
        let mut depth = vec![usize::MAX; n];
        for i in 0..n {
            let mut chain = Vec::new();
            let mut k = i;
            loop {
                if depth[k] != usize::MAX {
                    break;
                }
                if chain.len() > n {
                    return Err(AnimError::Skeleton(format!(
                        "cycle in parents at joint {i}"
                    )));
                }
                chain.push(k);
                match joints[k].parent {
                    Some(p) => k = p,
                    None => break,
                }
            }
            // Resolve depths from the top of the chain down.
            for &c in chain.iter().rev() {
                depth[c] = match joints[c].parent {
                    None => 0,
                    Some(p) => {
                        if depth[p] == usize::MAX {
                            return Err(AnimError::Skeleton(format!(
                                "cycle in parents at joint {c}"
                            )));
                        }
                        depth[p] + 1
                    }
                };
            }
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| depth[i]);
        Ok(Self { joints, order, pre })
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// True when there are no joints.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Parents-first evaluation order.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// The fixed non-joint transform above joint `j` (see the type doc).
    pub fn pre_transform(&self, j: usize) -> Mat4 {
        self.pre[j]
    }

    /// Moves the whole skeleton by the scene-space transform `m` (e.g. a turn about the
    /// vertical): every root's pre-transform becomes `m · pre`, so every pose of it, rest and
    /// animated, comes out moved by `m`; local transforms and clips stay valid.
    pub fn transform_roots(&mut self, m: Mat4) {
        for (j, pre) in self.pre.iter_mut().enumerate() {
            if self.joints[j].parent.is_none() {
                *pre = m * *pre;
            }
        }
    }

    /// Index of the first joint with exactly this (non-empty) name.
    pub fn find(&self, name: &str) -> Option<usize> {
        if name.is_empty() {
            return None;
        }
        self.joints.iter().position(|j| j.name == name)
    }

    /// The children of joint `j`, in index order.
    pub fn children(&self, j: usize) -> Vec<usize> {
        self.joints
            .iter()
            .enumerate()
            .filter(|(_, c)| c.parent == Some(j))
            .map(|(i, _)| i)
            .collect()
    }

    /// Root joints (no parent), in index order.
    pub fn roots(&self) -> Vec<usize> {
        (0..self.len())
            .filter(|&i| self.joints[i].parent.is_none())
            .collect()
    }

    /// Printable label: the name, or `#index` when unnamed.
    pub fn label(&self, j: usize) -> String {
        let n = &self.joints[j].name;
        if n.is_empty() {
            format!("#{j}")
        } else {
            n.clone()
        }
    }

    /// Number of parent links from joint `j` up to its root.
    pub fn depth(&self, j: usize) -> usize {
        let mut d = 0;
        let mut k = j;
        while let Some(p) = self.joints[k].parent {
            d += 1;
            k = p;
        }
        d
    }

    /// True when `ancestor` is `j` or one of its ancestors.
    pub fn is_ancestor(&self, ancestor: usize, j: usize) -> bool {
        let mut k = Some(j);
        while let Some(c) = k {
            if c == ancestor {
                return true;
            }
            k = self.joints[c].parent;
        }
        false
    }

    /// The scene-space frame that joint `j`'s local transform is expressed in:
    /// `world[parent] * pre[j]` (or `pre[j]` for a root), given already-computed world matrices.
    pub fn parent_frame(&self, world: &[Mat4], j: usize) -> Mat4 {
        match self.joints[j].parent {
            Some(p) => world[p] * self.pre[j],
            None => self.pre[j],
        }
    }

    /// Rest local transforms of all joints.
    pub fn rest_locals(&self) -> Vec<Transform> {
        self.joints.iter().map(|j| j.rest).collect()
    }

    /// Scene-space world matrices of the rest pose.
    pub fn rest_world(&self) -> Vec<Mat4> {
        let mut w = vec![Mat4::IDENTITY; self.len()];
        for &j in &self.order {
            w[j] = self.parent_frame(&w, j) * self.joints[j].rest.to_mat4();
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn joint(name: &str, parent: Option<usize>, y: f32) -> Joint {
        Joint {
            name: name.into(),
            parent,
            rest: Transform {
                translation: Vec3::new(0.0, y, 0.0),
                ..Transform::IDENTITY
            },
            inverse_bind: Mat4::IDENTITY,
        }
    }

    #[test]
    fn order_is_parents_first_even_when_listed_backwards() {
        let s = Skeleton::new(vec![
            joint("c", Some(1), 1.0),
            joint("b", Some(2), 1.0),
            joint("a", None, 1.0),
        ])
        .unwrap();
        assert_eq!(s.order(), &[2, 1, 0]);
        let w = s.rest_world();
        assert!((w[0].w_axis.y - 3.0).abs() < 1e-6);
        assert_eq!(s.find("b"), Some(1));
        assert_eq!(s.children(2), vec![1]);
        assert_eq!(s.depth(0), 2);
    }

    #[test]
    fn cycles_and_bad_parents_are_errors() {
        assert!(Skeleton::new(vec![joint("a", Some(1), 0.0), joint("b", Some(0), 0.0)]).is_err());
        assert!(Skeleton::new(vec![joint("a", Some(5), 0.0)]).is_err());
        assert!(Skeleton::new(vec![joint("a", Some(0), 0.0)]).is_err());
    }
}
