//! Why a region's polygon is degenerate.

use std::fmt;

/// Why a polygon is degenerate. Edges and vertices are numbered from 1; edge
/// i runs from vertex i to vertex i+1 (the last back to the first).
#[derive(Debug, Clone, PartialEq)]
pub enum PolygonFault {
    /// Fewer than 3 vertices.
    TooFewVertices {
        /// Vertices found.
        vertices: usize,
    },
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// The vertex.
        vertex: usize,
    },
    /// Two neighbouring vertices coincide (often the first repeated at the end).
    RepeatedVertex {
        /// The later vertex.
        vertex: usize,
        /// The vertex it repeats.
        same_as: usize,
    },
    /// Two neighbouring vertices differ but lie closer than the geometry
    /// tolerance (1e-12 in u, v): a region too thin to tell its sides apart.
    TooClose {
        /// The later vertex.
        vertex: usize,
        /// Its neighbour.
        to: usize,
        /// Their distance in (u, v).
        distance: f64,
    },
    /// The vertices enclose no area (all on one line).
    ZeroArea,
    /// Two edges cross, touch or run along each other.
    SelfIntersecting {
        /// One edge.
        edge_a: usize,
        /// The other edge.
        edge_b: usize,
    },
}

impl fmt::Display for PolygonFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PolygonFault::TooFewVertices { vertices } => {
                write!(f, "{vertices} vertices, a polygon needs at least 3")
            }
            PolygonFault::NonFinite { vertex } => {
                write!(f, "vertex {vertex} is not a finite (u, v) pair")
            }
            PolygonFault::RepeatedVertex { vertex, same_as } => write!(
                f,
                "vertex {vertex} repeats vertex {same_as}: list each corner once (the polygon closes itself)"
            ),
            PolygonFault::TooClose { vertex, to, distance } => write!(
                f,
                "vertices {to} and {vertex} are only {distance:.1e} apart in (u, v), below the tolerance 1e-12: the region is too thin; widen it or merge it into a neighbour"
            ),
            PolygonFault::ZeroArea => write!(f, "zero area: the vertices lie on one line"),
            PolygonFault::SelfIntersecting { edge_a, edge_b } => write!(
                f,
                "self-intersecting: edges {edge_a} and {edge_b} cross or touch; list the corners in order around the boundary"
            ),
        }
    }
}
