//! The contact solve's rows grouped by leg, and their fixed slots in the
//! WGSL kernel ([`super::layout`] packs them into the model buffer).

use crate::model::RobotModel;

/// The contact solve's rows grouped by leg: a row belongs to the branch of
/// the tree its body is on ([`RobotModel::branches`]; the base's own spheres
/// form a group too), groups numbered in row order. Rows are numbered
/// spheres first (`3 · c + d`), then joint limits (`3 · nc + j`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RowGroups {
    /// Each group's rows, in row order.
    pub members: Vec<Vec<u32>>,
}

impl RowGroups {
    /// The grouping of `model`'s rows.
    pub fn new(model: &RobotModel) -> Self {
        let branches = model.branches();
        let bodies = model.contacts.iter().flat_map(|c| [c.body; 3]);
        let row_body = bodies.chain(1..model.num_bodies());
        let mut starts: Vec<usize> = Vec::new();
        let mut members: Vec<Vec<u32>> = Vec::new();
        for (row, body) in row_body.enumerate() {
            let start = branches[body].start;
            let k = starts.iter().position(|&s| s == start).unwrap_or_else(|| {
                starts.push(start);
                members.push(Vec::new());
                starts.len() - 1
            });
            members[k].push(row as u32);
        }
        Self { members }
    }

    /// Rows in the largest group.
    pub fn max_len(&self) -> u32 {
        self.members
            .iter()
            .map(|m| m.len() as u32)
            .max()
            .unwrap_or(0)
    }

    /// Each row's slot (group-major, `max_len` slots per group),
    /// `[rows]`.
    pub fn row_slots(&self) -> Vec<u32> {
        let rows = self.members.iter().map(Vec::len).sum();
        let mut slot = vec![0; rows];
        for (g, m) in self.members.iter().enumerate() {
            for (k, &r) in m.iter().enumerate() {
                slot[r as usize] = g as u32 * self.max_len() + k as u32;
            }
        }
        slot
    }
}
