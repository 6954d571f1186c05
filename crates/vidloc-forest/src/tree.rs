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

/// Why parts do not make a tree ([`Tree::from_parts`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TreeError {
    #[error("tree has no nodes")]
    NoNodes,
    #[error("node {node} has child {child} out of order or range")]
    Child { node: usize, child: u32 },
    #[error("node {node} has a non-finite threshold")]
    Threshold { node: usize },
    #[error("node {node} points to leaf {leaf} of {leaves}")]
    Leaf { node: usize, leaf: u32, leaves: usize },
    #[error("leaf {leaf} has a non-finite mode")]
    Mode { leaf: usize },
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
    pub fn from_parts(nodes: Vec<Node>, leaves: Vec<Vec<Mode>>) -> Result<Tree, TreeError> {
        if nodes.is_empty() {
            return Err(TreeError::NoNodes);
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
                            return Err(TreeError::Child { node: i, child: c });
                        }
                    }
                    if !threshold.is_finite() {
                        return Err(TreeError::Threshold { node: i });
                    }
                }
                Node::Leaf(l) if l as usize >= leaves.len() => {
                    return Err(TreeError::Leaf {
                        node: i,
                        leaf: l,
                        leaves: leaves.len(),
                    });
                }
                Node::Leaf(_) => {}
            }
        }
        for (l, modes) in leaves.iter().enumerate() {
            if modes
                .iter()
                .any(|m| !m.weight.is_finite() || m.position.iter().any(|p| !p.is_finite()))
            {
                return Err(TreeError::Mode { leaf: l });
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
