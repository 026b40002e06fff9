//! The coupling's dependency graph: algebraic loops and the Gauss–Seidel order.
//!
//! Nodes are the connected variables `(component, port)`. A connection is an edge from its
//! start to its end; inside a component, an input is an edge to every connected output that
//! depends on it directly (the FMU's `ModelStructure/Outputs` dependencies; no attribute
//! means every input). A cycle of such edges is an algebraic loop: its values at one time
//! depend on themselves, so initialization cannot order them and this master refuses it.

use std::collections::{HashMap, HashSet};

/// A connected variable: component and port index.
pub type Node = (usize, usize);

/// Edges of one component: `feeds[u]` lists the outputs the input port `u` acts on directly.
#[derive(Debug, Clone, Default)]
pub struct Feedthrough {
    /// `(input port, output port)` pairs.
    pub pairs: Vec<(usize, usize)>,
}

impl Feedthrough {
    /// The output ports input port `input` acts on directly.
    pub fn outputs_of(&self, input: usize) -> impl Iterator<Item = usize> + '_ {
        self.pairs
            .iter()
            .filter(move |(u, _)| *u == input)
            .map(|(_, y)| *y)
    }
}

/// A connection: `from` (an output) feeds `to` (an input).
#[derive(Debug, Clone, Copy)]
pub struct Edge {
    /// The start.
    pub from: Node,
    /// The end.
    pub to: Node,
}

/// The first algebraic loop found, as the nodes along it (the first repeated at the end), or
/// `None`.
pub fn algebraic_loop(edges: &[Edge], feedthrough: &[Feedthrough]) -> Option<Vec<Node>> {
    // Each node's connections, in the edges' order: searching all edges for every node
    // made many connections quadratic.
    let mut connected: HashMap<Node, Vec<Node>> = HashMap::new();
    for e in edges {
        connected.entry(e.from).or_default().push(e.to);
    }
    // Successors of a node: through a connection, or through the component.
    let successors = |node: Node| -> Vec<Node> {
        let mut next: Vec<Node> = connected.get(&node).cloned().unwrap_or_default();
        next.extend(feedthrough[node.0].outputs_of(node.1).map(|y| (node.0, y)));
        next
    };
    let mut nodes: Vec<Node> = edges.iter().flat_map(|e| [e.from, e.to]).collect();
    nodes.sort_unstable();
    nodes.dedup();
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        OnPath,
        Done,
    }
    let mut mark = vec![Mark::New; nodes.len()];
    let index = |n: Node| nodes.binary_search(&n).ok();
    for start in 0..nodes.len() {
        if mark[start] != Mark::New {
            continue;
        }
        // Iterative depth-first search; `path` holds the nodes on the current path with
        // their successors still to visit.
        let mut path: Vec<(usize, Vec<Node>)> = vec![(start, successors(nodes[start]))];
        mark[start] = Mark::OnPath;
        while let Some((at, pending)) = path.last_mut() {
            let at = *at;
            match pending.pop() {
                Some(next) => {
                    let Some(j) = index(next) else { continue };
                    match mark[j] {
                        Mark::OnPath => {
                            let from = path.iter().position(|(i, _)| *i == j).unwrap_or(0);
                            let mut cycle: Vec<Node> =
                                path[from..].iter().map(|(i, _)| nodes[*i]).collect();
                            cycle.push(nodes[j]);
                            return Some(cycle);
                        }
                        Mark::New => {
                            mark[j] = Mark::OnPath;
                            path.push((j, successors(next)));
                        }
                        Mark::Done => {}
                    }
                }
                None => {
                    mark[at] = Mark::Done;
                    path.pop();
                }
            }
        }
    }
    None
}

/// The Gauss–Seidel order of `components` components.
///
/// A connection A.y → B.u must be kept in order (A before B) when B's input u acts directly
/// on an output of B that feeds another component: then B's new outputs are consistent with
/// A's new ones. A connection into an input that acts on no connected output (a segment's
/// torque, which moves its angle only through the integration) may lag by a step. Among the
/// components whose kept predecessors are placed, one whose every source is placed goes
/// first (the data's direction), then the SSD's order; should the kept connections form a
/// cycle, the earliest component in the SSD goes first.
pub fn gauss_seidel_order(
    components: usize,
    edges: &[Edge],
    feedthrough: &[Feedthrough],
) -> Vec<usize> {
    let sources: HashSet<Node> = edges.iter().map(|e| e.from).collect();
    let connected_output = |node: Node| sources.contains(&node);
    let between: Vec<&Edge> = edges.iter().filter(|e| e.from.0 != e.to.0).collect();
    let kept: Vec<(usize, usize)> = between
        .iter()
        .filter(|e| {
            feedthrough[e.to.0]
                .outputs_of(e.to.1)
                .any(|y| connected_output((e.to.0, y)))
        })
        .map(|e| (e.from.0, e.to.0))
        .collect();
    let all: Vec<(usize, usize)> = between.iter().map(|e| (e.from.0, e.to.0)).collect();
    let mut placed = vec![false; components];
    let mut order = Vec::with_capacity(components);
    while order.len() < components {
        let waits = |c: usize, on: &[(usize, usize)], placed: &[bool]| {
            on.iter().any(|&(a, b)| b == c && !placed[a])
        };
        let ready: Vec<usize> = (0..components)
            .filter(|&c| !placed[c] && !waits(c, &kept, &placed))
            .collect();
        let next = ready
            .iter()
            .copied()
            .find(|&c| !waits(c, &all, &placed))
            .or(ready.first().copied())
            .or((0..components).find(|&c| !placed[c]))
            .unwrap_or(0);
        placed[next] = true;
        order.push(next);
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    fn through(pairs: &[(usize, usize)]) -> Feedthrough {
        Feedthrough {
            pairs: pairs.to_vec(),
        }
    }

    #[test]
    fn segment_then_muscle() {
        // 0 = segment (ports: 0 torque in, 1 angle out, 2 alpha out; torque acts on alpha),
        // 1 = muscle (ports: 0 angle in, 1 moment out; angle acts on moment).
        let edges = [
            Edge {
                from: (0, 1),
                to: (1, 0),
            },
            Edge {
                from: (1, 1),
                to: (0, 0),
            },
        ];
        let feed = [through(&[(0, 2)]), through(&[(0, 1)])];
        assert_eq!(algebraic_loop(&edges, &feed), None);
        assert_eq!(gauss_seidel_order(2, &edges, &feed), [0, 1]);
        // The muscle listed first changes nothing: its input is the one kept in order.
        let swapped = [
            Edge {
                from: (1, 1),
                to: (0, 0),
            },
            Edge {
                from: (0, 1),
                to: (1, 0),
            },
        ];
        let feed_swapped = [through(&[(0, 1)]), through(&[(0, 2)])];
        let edges_swapped: Vec<Edge> = swapped
            .iter()
            .map(|e| Edge {
                from: (1 - e.from.0, e.from.1),
                to: (1 - e.to.0, e.to.1),
            })
            .collect();
        assert_eq!(gauss_seidel_order(2, &edges_swapped, &feed_swapped), [1, 0]);
    }

    #[test]
    fn finds_the_loop() {
        // Both components feed through: a.u → a.y → b.u → b.y → a.u.
        let edges = [
            Edge {
                from: (0, 1),
                to: (1, 0),
            },
            Edge {
                from: (1, 1),
                to: (0, 0),
            },
        ];
        let feed = [through(&[(0, 1)]), through(&[(0, 1)])];
        let cycle = algebraic_loop(&edges, &feed).unwrap();
        assert_eq!(cycle.first(), cycle.last());
        assert_eq!(cycle.len(), 5);
        // A chain is no loop, and its order follows the data.
        let chain = [
            Edge {
                from: (2, 1),
                to: (0, 0),
            },
            Edge {
                from: (0, 1),
                to: (1, 0),
            },
        ];
        let feed = [through(&[(0, 1)]), through(&[(0, 1)]), through(&[])];
        assert_eq!(algebraic_loop(&chain, &feed), None);
        assert_eq!(gauss_seidel_order(3, &chain, &feed), [2, 0, 1]);
    }
}
