//! A trained regression tree: split nodes with depth-adaptive features, leaves with modes.
//!
//! Nodes live in one flat array (children always after their parent, which the model loader
//! checks), so a lookup is a loop without recursion and a loaded tree cannot cycle.

use crate::feature::SplitFeature;
use crate::image::RgbdImage;
use crate::meanshift::Mode;

/// One node of a tree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Node {
    /// Go to `left` when the feature response is `< threshold`, else to `right`.
    Split {
        /// The feature evaluated here.
        feature: SplitFeature,
        /// Decision threshold on its response.
        threshold: f32,
        /// Index of the left child.
        left: u32,
        /// Index of the right child.
        right: u32,
    },
    /// A leaf: index into the tree's leaves.
    Leaf(u32),
}

/// A regression tree from pixels to scene-coordinate modes.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    nodes: Vec<Node>,
    leaves: Vec<Vec<Mode>>,
}

impl Tree {
    /// From its parts, checked: at least one node, every child index after its parent and in
    /// range, every leaf index in range, every mode finite. The error says what is wrong.
    pub fn from_parts(nodes: Vec<Node>, leaves: Vec<Vec<Mode>>) -> Result<Tree, String> {
        if nodes.is_empty() {
            return Err("tree has no nodes".into());
        }
        for (i, n) in nodes.iter().enumerate() {
            match *n {
                Node::Split {
                    left,
                    right,
                    threshold,
                    ..
                } => {
                    for c in [left, right] {
                        if c as usize <= i || c as usize >= nodes.len() {
                            return Err(format!("node {i} has child {c} out of order or range"));
                        }
                    }
                    if !threshold.is_finite() {
                        return Err(format!("node {i} has a non-finite threshold"));
                    }
                }
                Node::Leaf(l) if l as usize >= leaves.len() => {
                    return Err(format!("node {i} points to leaf {l} of {}", leaves.len()));
                }
                Node::Leaf(_) => {}
            }
        }
        for (l, modes) in leaves.iter().enumerate() {
            if modes
                .iter()
                .any(|m| !m.weight.is_finite() || m.position.iter().any(|p| !p.is_finite()))
            {
                return Err(format!("leaf {l} has a non-finite mode"));
            }
        }
        Ok(Tree { nodes, leaves })
    }

    /// The nodes, root first.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The leaves' modes.
    pub fn leaves(&self) -> &[Vec<Mode>] {
        &self.leaves
    }

    /// Depth of the deepest leaf (a lone root leaf has depth 0).
    pub fn depth(&self) -> usize {
        let mut depth = vec![0usize; self.nodes.len()];
        let mut max = 0;
        for (i, n) in self.nodes.iter().enumerate() {
            if let Node::Split { left, right, .. } = *n {
                depth[left as usize] = depth[i] + 1;
                depth[right as usize] = depth[i] + 1;
                max = max.max(depth[i] + 1);
            }
        }
        max
    }

    /// The modes of the leaf that pixel `(u, v)` (depth `depth` metres) reaches.
    #[inline]
    pub fn predict(&self, image: &RgbdImage, focal: [f32; 2], u: u16, v: u16, depth: f32) -> &[Mode] {
        &self.leaves[self.leaf_index(image, focal, u, v, depth) as usize]
    }

    /// Index (into [`Tree::leaves`]) of the leaf that pixel `(u, v)` of depth `depth` reaches.
    #[inline]
    pub fn leaf_index(&self, image: &RgbdImage, focal: [f32; 2], u: u16, v: u16, depth: f32) -> u32 {
        let mut i = 0usize;
        loop {
            match self.nodes[i] {
                Node::Split {
                    feature,
                    threshold,
                    left,
                    right,
                } => {
                    let r = feature.response(image, focal, u, v, depth);
                    i = if r < threshold {
                        left as usize
                    } else {
                        right as usize
                    };
                }
                Node::Leaf(l) => return l,
            }
        }
    }

    /// The same split structure with other leaf modes (one entry per leaf, finite).
    pub(crate) fn with_leaves(self, leaves: Vec<Vec<Mode>>) -> Tree {
        assert_eq!(leaves.len(), self.leaves.len(), "one mode list per leaf");
        Tree {
            nodes: self.nodes,
            leaves,
        }
    }
}
