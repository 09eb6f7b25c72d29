//! Gmsh `.msh` import, ASCII formats 4.1 and 2.2: linear tetrahedra (element type 4)
//! become the mesh, and every named physical surface group of triangles (type 2)
//! becomes a node set of that name (`bottom` and `top` are the glued faces).

use crate::mesh::{Mesh, MeshError};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// A refused `.msh` file: the line (1-based) and what was wrong there.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GmshError {
    #[error("line {line}: {message}")]
    Syntax { line: usize, message: String },
    #[error(transparent)]
    Mesh(#[from] MeshError),
}

struct Lines<'a> {
    lines: Vec<(usize, &'a str)>,
    pos: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Lines<'a> {
        let lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty()).collect();
        Lines { lines, pos: 0 }
    }
    fn line_no(&self) -> usize {
        self.lines.get(self.pos).map(|l| l.0).unwrap_or_else(|| self.lines.last().map(|l| l.0 + 1).unwrap_or(1))
    }
    fn err<T>(&self, message: impl Into<String>) -> Result<T, GmshError> {
        Err(GmshError::Syntax { line: self.line_no(), message: message.into() })
    }
    fn next(&mut self, what: &str) -> Result<&'a str, GmshError> {
        match self.lines.get(self.pos) {
            Some(&(_, l)) => {
                self.pos += 1;
                Ok(l)
            }
            None => self.err(format!("the file ended; expected {what}")),
        }
    }
    /// The next line as numbers of type T, at least `min` of them.
    fn numbers<T: std::str::FromStr>(&mut self, min: usize, what: &str) -> Result<Vec<T>, GmshError> {
        let line = self.lines.get(self.pos).map(|l| l.0).unwrap_or(0);
        let text = self.next(what)?;
        let v: Result<Vec<T>, _> = text.split_whitespace().map(str::parse).collect();
        match v {
            Ok(v) if v.len() >= min => Ok(v),
            _ => Err(GmshError::Syntax { line, message: format!("expected {what}, found '{text}'") }),
        }
    }
    fn skip_section(&mut self, name: &str) -> Result<(), GmshError> {
        let end = format!("$End{}", &name[1..]);
        loop {
            if self.next(&end)? == end {
                return Ok(());
            }
        }
    }
}

/// Parses `.msh` text; coordinates are multiplied by `scale` (e.g. 1e-3 for a mesh in mm).
pub fn parse(text: &str, scale: f64) -> Result<Mesh, GmshError> {
    let mut lines = Lines::new(text);
    let mut version = None;
    let mut names: HashMap<(i64, i64), String> = HashMap::new();
    // Surface entity tag -> physical tags (format 4).
    let mut surface_physicals: HashMap<i64, Vec<i64>> = HashMap::new();
    let mut node_index: HashMap<i64, usize> = HashMap::new();
    let mut nodes = Vec::new();
    let mut tets_tags: Vec<[i64; 4]> = Vec::new();
    let mut tris: Vec<(i64, [i64; 3])> = Vec::new(); // (physical tag, nodes)
    while lines.pos < lines.lines.len() {
        let head = lines.next("a section")?;
        match head {
            "$MeshFormat" => {
                let v = lines.numbers::<f64>(3, "'version file-type data-size'")?;
                if v[1] != 0.0 {
                    return lines.err("binary .msh files are not supported; save as ASCII (Mesh.Binary = 0)");
                }
                if !(v[0] == 2.2 || (4.0..5.0).contains(&v[0])) {
                    return lines.err(format!("format {} is not supported; expected 4.1 or 2.2", v[0]));
                }
                version = Some(v[0]);
                lines.skip_section("$MeshFormat")?;
            }
            "$PhysicalNames" => {
                let n = lines.numbers::<usize>(1, "the number of physical names")?[0];
                for _ in 0..n {
                    let line = lines.next("'dim tag \"name\"'")?;
                    let mut it = line.splitn(3, char::is_whitespace);
                    let dim = it.next().and_then(|s| s.parse().ok());
                    let tag = it.next().and_then(|s| s.parse().ok());
                    let name = it.next().map(|s| s.trim().trim_matches('"').to_string());
                    match (dim, tag, name) {
                        (Some(d), Some(t), Some(n)) => {
                            names.insert((d, t), n);
                        }
                        _ => {
                            return Err(GmshError::Syntax {
                                line: lines.line_no() - 1,
                                message: format!("expected 'dim tag \"name\"', found '{line}'"),
                            })
                        }
                    }
                }
                lines.skip_section("$PhysicalNames")?;
            }
            "$Entities" => {
                let counts = lines.numbers::<usize>(4, "'points curves surfaces volumes'")?;
                for _ in 0..counts[0] {
                    lines.next("a point entity")?;
                }
                for _ in 0..counts[1] {
                    lines.next("a curve entity")?;
                }
                for _ in 0..counts[2] {
                    let v = lines.numbers::<f64>(8, "a surface entity")?;
                    let np = v[7] as usize;
                    if v.len() < 8 + np {
                        return lines.err("a surface entity lists fewer physical tags than it declares");
                    }
                    surface_physicals.insert(v[0] as i64, v[8..8 + np].iter().map(|&t| t as i64).collect());
                }
                lines.skip_section("$Entities")?;
            }
            "$Nodes" if version == Some(2.2) => {
                let n = lines.numbers::<usize>(1, "the number of nodes")?[0];
                for _ in 0..n {
                    let v = lines.numbers::<f64>(4, "'tag x y z'")?;
                    node_index.insert(v[0] as i64, nodes.len());
                    nodes.push([v[1] * scale, v[2] * scale, v[3] * scale]);
                }
                lines.skip_section("$Nodes")?;
            }
            "$Nodes" if version.is_some() => {
                let blocks = lines.numbers::<usize>(4, "'blocks nodes min-tag max-tag'")?[0];
                for _ in 0..blocks {
                    let b = lines.numbers::<i64>(4, "'entity-dim entity-tag parametric count'")?;
                    if b[2] != 0 {
                        return lines.err("parametric node coordinates are not supported");
                    }
                    let count = b[3] as usize;
                    let mut tags = Vec::with_capacity(count);
                    for _ in 0..count {
                        tags.push(lines.numbers::<i64>(1, "a node tag")?[0]);
                    }
                    for tag in tags {
                        let v = lines.numbers::<f64>(3, "'x y z'")?;
                        node_index.insert(tag, nodes.len());
                        nodes.push([v[0] * scale, v[1] * scale, v[2] * scale]);
                    }
                }
                lines.skip_section("$Nodes")?;
            }
            "$Elements" if version == Some(2.2) => {
                let n = lines.numbers::<usize>(1, "the number of elements")?[0];
                for _ in 0..n {
                    let v = lines.numbers::<i64>(3, "'tag type ntags tags... nodes...'")?;
                    let ntags = v[2] as usize;
                    let conn = &v[(3 + ntags).min(v.len())..];
                    let physical = if ntags > 0 { v[3] } else { 0 };
                    match (v[1], conn.len()) {
                        (4, 4) => tets_tags.push([conn[0], conn[1], conn[2], conn[3]]),
                        (2, 3) => tris.push((physical, [conn[0], conn[1], conn[2]])),
                        (4, _) | (2, _) => {
                            return Err(GmshError::Syntax {
                                line: lines.line_no() - 1,
                                message: "an element has the wrong number of nodes".into(),
                            })
                        }
                        _ => {}
                    }
                }
                lines.skip_section("$Elements")?;
            }
            "$Elements" if version.is_some() => {
                let blocks = lines.numbers::<usize>(4, "'blocks elements min-tag max-tag'")?[0];
                for _ in 0..blocks {
                    let b = lines.numbers::<i64>(4, "'entity-dim entity-tag type count'")?;
                    let (dim, entity, kind, count) = (b[0], b[1], b[2], b[3] as usize);
                    for _ in 0..count {
                        let v = lines.numbers::<i64>(1, "'tag nodes...'")?;
                        match kind {
                            4 if v.len() == 5 => tets_tags.push([v[1], v[2], v[3], v[4]]),
                            2 if v.len() == 4 && dim == 2 => {
                                for &p in surface_physicals.get(&entity).map(|v| v.as_slice()).unwrap_or(&[]) {
                                    tris.push((p, [v[1], v[2], v[3]]));
                                }
                            }
                            4 | 2 => {
                                return Err(GmshError::Syntax {
                                    line: lines.line_no() - 1,
                                    message: "an element has the wrong number of nodes".into(),
                                })
                            }
                            _ => {}
                        }
                    }
                }
                lines.skip_section("$Elements")?;
            }
            "$Nodes" | "$Elements" => return lines.err("$MeshFormat must come first"),
            s if s.starts_with('$') => lines.skip_section(s)?,
            s => return lines.err(format!("expected a section such as $Nodes, found '{s}'")),
        }
    }
    if version.is_none() {
        return Err(GmshError::Syntax { line: 1, message: "no $MeshFormat section: not a Gmsh .msh file".into() });
    }
    let lookup = |tag: i64| {
        node_index.get(&tag).copied().ok_or_else(|| GmshError::Syntax {
            line: 0,
            message: format!("element refers to node tag {tag}, which $Nodes does not define"),
        })
    };
    let mut tets = Vec::with_capacity(tets_tags.len());
    for t in &tets_tags {
        tets.push([lookup(t[0])?, lookup(t[1])?, lookup(t[2])?, lookup(t[3])?]);
    }
    let mut sets: BTreeMap<String, BTreeSet<usize>> = BTreeMap::new();
    for (physical, tri) in &tris {
        if let Some(name) = names.get(&(2, *physical)) {
            let set = sets.entry(name.clone()).or_default();
            for &n in tri {
                set.insert(lookup(n)?);
            }
        }
    }
    let node_sets = sets.into_iter().map(|(k, v)| (k, v.into_iter().collect())).collect();
    let mesh = Mesh { nodes, tets, node_sets };
    mesh.validate()?;
    Ok(mesh)
}

/// Reads a `.msh` file; errors name the file and line.
pub fn read(path: &std::path::Path, scale: f64) -> Result<Mesh, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse(&text, scale).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    // Two tets sharing a face, with
    // the bottom triangle as physical group "bottom" and the top one as "top".
    const V4: &str = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n3\n2 1 \"bottom\"\n2 2 \"top\"\n3 3 \"foam\"\n$EndPhysicalNames\n$Entities\n0 0 2 1\n1 0 0 0 1 1 0 1 1 0\n2 0 0 1 1 1 1 1 2 0\n1 0 0 0 1 1 1 1 3 0\n$EndEntities\n$Nodes\n1 5 1 5\n3 1 0 5\n1\n2\n3\n4\n5\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n$EndNodes\n$Elements\n3 4 1 4\n2 1 2 1\n1 1 2 3\n2 2 2 1\n2 4 5 2\n3 1 4 2\n3 1 2 3 4\n4 3 2 5 4\n$EndElements\n";

    #[test]
    fn reads_format_4() {
        let m = parse(V4, 1.0).unwrap();
        assert_eq!(m.tets.len(), 2);
        assert_eq!(m.node_sets["bottom"], vec![0, 1, 2]);
        assert_eq!(m.node_sets["top"], vec![1, 3, 4]);
    }

    #[test]
    fn reads_format_2() {
        let text = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 7 \"top\"\n$EndPhysicalNames\n$Nodes\n4\n1 0 0 0\n2 1000 0 0\n3 0 1000 0\n4 0 0 1000\n$EndNodes\n$Elements\n2\n1 2 2 7 1 2 3 4\n2 4 2 1 1 1 2 3 4\n$EndElements\n";
        let m = parse(text, 1e-3).unwrap();
        assert_eq!(m.nodes[1], [1.0, 0.0, 0.0]);
        assert_eq!(m.node_sets["top"], vec![1, 2, 3]);
    }

    #[test]
    fn errors_name_the_line() {
        let bad = V4.replace("0 1 0\n", "0 one 0\n");
        let e = parse(&bad, 1.0).unwrap_err().to_string();
        assert!(e.starts_with("line 26:"), "{e}");
        let inverted = V4.replace("3 1 2 3 4\n", "3 2 1 3 4\n");
        assert!(matches!(parse(&inverted, 1.0), Err(GmshError::Mesh(MeshError::Inverted { element: 0, .. }))));
        assert!(parse("hello\n", 1.0).is_err());
        let m = parse(V4, 1.0).unwrap();
        assert!(m.node_set("seat").unwrap_err().to_string().contains("present: bottom, top"));
    }
}
