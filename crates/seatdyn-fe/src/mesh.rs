//! Linear tetrahedral meshes: the generated cushion blocks, named node sets (the glued
//! `bottom` and `top` faces), validation and a quality report. Coordinates in m, z up.

use std::collections::{BTreeMap, HashMap};

/// A tet4 mesh. Every element is positively oriented (`volume > 0`) once validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub nodes: Vec<[f64; 3]>,
    pub tets: Vec<[usize; 4]>,
    /// Named node sets; the solver needs `bottom` (on the platform) and `top` (under the indenter).
    pub node_sets: BTreeMap<String, Vec<usize>>,
}

/// Why a mesh was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error("the mesh has no tetrahedra")]
    Empty,
    #[error("element {element} refers to node {node}, but the mesh has {count} nodes")]
    NodeIndex { element: usize, node: usize, count: usize },
    #[error("element {element} is inverted or degenerate (volume {volume:e} m^3); expected a positive volume")]
    Inverted { element: usize, volume: f64 },
    #[error("the surface is not manifold: a face of nodes {face:?} is shared by {count} elements (at most 2 allowed)")]
    NonManifold { face: [usize; 3], count: usize },
    #[error("the mesh has no node set '{name}' (a physical surface group of that name); present: {present}")]
    MissingGroup { name: String, present: String },
    #[error("{0}")]
    Geometry(String),
}

/// Mesh quality figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    pub elements: usize,
    pub nodes: usize,
    /// Smallest dihedral angle over all elements, degrees (70.53 for a regular tet).
    pub min_dihedral_deg: f64,
    /// Largest aspect ratio: longest edge over `2√6` times the inradius (1 for a regular tet).
    pub max_aspect_ratio: f64,
    /// Total volume, m³.
    pub volume: f64,
}

/// Signed volume of a tet, m³.
pub fn tet_volume(x: &[[f64; 3]; 4]) -> f64 {
    let e = |a: usize| [x[a][0] - x[0][0], x[a][1] - x[0][1], x[a][2] - x[0][2]];
    let (a, b, c) = (e(1), e(2), e(3));
    (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0
}

impl Mesh {
    /// The coordinates of element `e`'s nodes.
    pub fn element_nodes(&self, e: usize) -> [[f64; 3]; 4] {
        self.tets[e].map(|n| self.nodes[n])
    }

    /// The nodes of set `name`, or the error naming what is present.
    pub fn node_set(&self, name: &str) -> Result<&[usize], MeshError> {
        self.node_sets.get(name).map(|v| v.as_slice()).ok_or_else(|| MeshError::MissingGroup {
            name: name.to_string(),
            present: if self.node_sets.is_empty() {
                "none".into()
            } else {
                self.node_sets.keys().cloned().collect::<Vec<_>>().join(", ")
            },
        })
    }

    /// Checks node indices, orientation and that no face is shared by more than two elements.
    pub fn validate(&self) -> Result<(), MeshError> {
        if self.tets.is_empty() {
            return Err(MeshError::Empty);
        }
        for (element, t) in self.tets.iter().enumerate() {
            if let Some(&node) = t.iter().find(|&&n| n >= self.nodes.len()) {
                return Err(MeshError::NodeIndex { element, node, count: self.nodes.len() });
            }
            let volume = tet_volume(&self.element_nodes(element));
            if volume.is_nan() || volume <= 0.0 {
                return Err(MeshError::Inverted { element, volume });
            }
        }
        let mut faces: HashMap<[usize; 3], usize> = HashMap::new();
        for t in &self.tets {
            for skip in 0..4 {
                let mut f = [0; 3];
                let mut k = 0;
                for (i, &n) in t.iter().enumerate() {
                    if i != skip {
                        f[k] = n;
                        k += 1;
                    }
                }
                f.sort_unstable();
                *faces.entry(f).or_insert(0) += 1;
            }
        }
        if let Some((face, &count)) = faces.iter().filter(|(_, &c)| c > 2).min() {
            return Err(MeshError::NonManifold { face: *face, count });
        }
        Ok(())
    }

    /// Dihedral angles, aspect ratios and volume.
    pub fn quality(&self) -> Quality {
        let mut min_dihedral = f64::INFINITY;
        let mut max_aspect: f64 = 0.0;
        let mut volume = 0.0;
        for e in 0..self.tets.len() {
            let x = self.element_nodes(e);
            let v = tet_volume(&x);
            volume += v;
            let sub = |a: usize, b: usize| [x[b][0] - x[a][0], x[b][1] - x[a][1], x[b][2] - x[a][2]];
            let cross = |a: [f64; 3], b: [f64; 3]| {
                [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
            };
            let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            // Outward-ish face normals: face opposite node i.
            let faces = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];
            let normals: Vec<[f64; 3]> = faces.iter().map(|f| cross(sub(f[0], f[1]), sub(f[0], f[2]))).collect();
            let areas: Vec<f64> = normals.iter().map(|n| 0.5 * dot(*n, *n).sqrt()).collect();
            for i in 0..4 {
                for j in i + 1..4 {
                    let cos = -dot(normals[i], normals[j]) / (4.0 * areas[i] * areas[j]);
                    min_dihedral = min_dihedral.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
                }
            }
            let mut longest: f64 = 0.0;
            for i in 0..4 {
                for j in i + 1..4 {
                    let d = sub(i, j);
                    longest = longest.max(dot(d, d).sqrt());
                }
            }
            let inradius = 3.0 * v / areas.iter().sum::<f64>();
            max_aspect = max_aspect.max(longest / (2.0 * 6f64.sqrt() * inradius));
        }
        Quality {
            elements: self.tets.len(),
            nodes: self.nodes.len(),
            min_dihedral_deg: min_dihedral,
            max_aspect_ratio: max_aspect,
            volume,
        }
    }
}

/// A cushion block footprint `length × width` (x, y) whose top follows `top(x, y)` (the
/// local thickness, m), meshed on a structured grid with about `size` spacing and every
/// grid cell cut into six tetrahedra along its main diagonal (a conforming Kuhn
/// subdivision). Node sets `bottom` (z = 0) and `top`.
fn structured(
    length: f64,
    width: f64,
    max_thickness: f64,
    size: f64,
    top: impl Fn(f64, f64) -> f64,
) -> Result<Mesh, MeshError> {
    for (name, v) in [("length", length), ("width", width), ("thickness", max_thickness), ("element size", size)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(MeshError::Geometry(format!("{name} = {v} m; expected a positive length")));
        }
    }
    let div = |l: f64| ((l / size).round() as usize).max(1);
    let (nx, ny, nz) = (div(length), div(width), div(max_thickness));
    if (nx + 1) * (ny + 1) * (nz + 1) > 5_000_000 {
        return Err(MeshError::Geometry(format!("element size {size} m gives more than 5 million nodes")));
    }
    let id = |i: usize, j: usize, k: usize| (k * (ny + 1) + j) * (nx + 1) + i;
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                let x = length * i as f64 / nx as f64;
                let y = width * j as f64 / ny as f64;
                let h = top(x, y);
                if !(h.is_finite() && h > 0.0) {
                    return Err(MeshError::Geometry(format!(
                        "thickness {h} m at x = {x} m, y = {y} m; expected positive"
                    )));
                }
                nodes.push([x, y, h * k as f64 / nz as f64]);
            }
        }
    }
    let perms = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    let mut tets = Vec::with_capacity(6 * nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                for p in perms {
                    let mut c = [i, j, k];
                    let mut t = [id(c[0], c[1], c[2]), 0, 0, 0];
                    for (s, &axis) in p.iter().enumerate() {
                        c[axis] += 1;
                        t[s + 1] = id(c[0], c[1], c[2]);
                    }
                    if tet_volume(&t.map(|n| nodes[n])) < 0.0 {
                        t.swap(1, 2);
                    }
                    tets.push(t);
                }
            }
        }
    }
    let layer = |k: usize| (0..=ny).flat_map(move |j| (0..=nx).map(move |i| id(i, j, k))).collect::<Vec<_>>();
    let node_sets = BTreeMap::from([("bottom".to_string(), layer(0)), ("top".to_string(), layer(nz))]);
    let mesh = Mesh { nodes, tets, node_sets };
    mesh.validate()?;
    Ok(mesh)
}

/// A rectangular block `length × width × thickness`, m.
pub fn block(length: f64, width: f64, thickness: f64, size: f64) -> Result<Mesh, MeshError> {
    structured(length, width, thickness, size, |_, _| thickness)
}

/// A seat cushion: footprint `length` (x, front at x = 0) × `width` (y), thickness
/// `thickness` at the centre rising by `bolster` towards the sides (quartic in y) and by
/// `front_roll` over the front quarter (cosine roll), so the top is contoured and the
/// thickness varies over the seat.
pub fn seat_cushion(
    length: f64,
    width: f64,
    thickness: f64,
    bolster: f64,
    front_roll: f64,
    size: f64,
) -> Result<Mesh, MeshError> {
    if !(bolster >= 0.0 && front_roll >= 0.0) {
        return Err(MeshError::Geometry(format!("bolster {bolster} m and front roll {front_roll} m must be >= 0")));
    }
    let top = move |x: f64, y: f64| {
        let s = 2.0 * y / width - 1.0;
        let front =
            if x < 0.25 * length { 0.5 * (1.0 + (std::f64::consts::PI * x / (0.25 * length)).cos()) } else { 0.0 };
        thickness + bolster * s.powi(4) + front_roll * front
    };
    structured(length, width, thickness + bolster + front_roll, size, top)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_volume_and_sets() {
        let m = block(0.4, 0.3, 0.08, 0.02).unwrap();
        let q = m.quality();
        assert_eq!(q.elements, 6 * 20 * 15 * 4);
        assert!((q.volume - 0.4 * 0.3 * 0.08).abs() < 1e-15);
        // Kuhn tets of a cube: smallest dihedral angle 45 degrees.
        let cube = block(1.0, 1.0, 1.0, 1.0).unwrap().quality();
        assert!((cube.min_dihedral_deg - 45.0).abs() < 1e-9);
        assert_eq!(m.node_set("top").unwrap().len(), 21 * 16);
        assert!(m.node_sets["bottom"].iter().all(|&n| m.nodes[n][2] == 0.0));
    }

    #[test]
    fn contoured_cushion_is_valid() {
        let m = seat_cushion(0.45, 0.45, 0.07, 0.03, 0.02, 0.015).unwrap();
        let top = m.node_set("top").unwrap();
        let z: Vec<f64> = top.iter().map(|&n| m.nodes[n][2]).collect();
        let (lo, hi) = z.iter().fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        assert!((lo - 0.07).abs() < 1e-3 && hi > 0.09, "{lo} {hi}");
        assert!(m.quality().min_dihedral_deg > 10.0);
    }

    #[test]
    fn bad_meshes_are_refused() {
        let mut m = block(1.0, 1.0, 1.0, 1.0).unwrap();
        m.tets[2].swap(0, 1);
        assert!(matches!(m.validate(), Err(MeshError::Inverted { element: 2, .. })));
        let mut m = block(1.0, 1.0, 1.0, 1.0).unwrap();
        let t = m.tets[0];
        m.nodes.push([0.3, 0.3, 0.3]);
        // A third element on one face of element 0.
        let n = m.nodes.len() - 1;
        let mut extra = [t[0], t[1], t[2], n];
        if tet_volume(&extra.map(|i| m.nodes[i])) < 0.0 {
            extra.swap(0, 1);
        }
        m.tets.push(extra);
        m.tets.push(extra);
        assert!(matches!(m.validate(), Err(MeshError::NonManifold { count: 3, .. })), "{:?}", m.validate());
        assert!(matches!(block(1.0, 1.0, 1.0, 1.0).unwrap().node_set("seat"), Err(MeshError::MissingGroup { .. })));
    }
}
