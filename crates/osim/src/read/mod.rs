//! `.osim` reader: XML to [`ModelDocument`], applying the legacy conversions of osim-format.md §1.
//!
//! roxmltree trees are read-only, so the conversions are applied while reading rather than by
//! rewriting the XML: each version-dependent rule is a small branch (see [`legacy`]), named
//! after the document version that introduced the new form.
//!
//! What this module does not do: physics, axis normalisation, tree validation (the compile step
//! in `exo-msk` does those).

mod force;
mod force_elements;
mod function;
mod joint;
mod legacy;
mod rotation;
mod wrap;
mod xml;

use std::collections::HashMap;
use std::path::Path;

use roxmltree::{Document, NodeId};

use crate::diagnostics::{Diagnostic, Severity};
use crate::document::*;
use crate::error::OsimError;
use xml::{Bound, Ctx, N, Res, child, child_any, elements, name_attr, set_items, text};

pub use wrap::{parse_quadrant, parse_wrap_method};

/// Options of [`read_model`] / [`parse_model`].
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    /// If true, any warning (e.g. an unsupported component that was ignored) becomes an error.
    pub strict: bool,
}

/// Read an `.osim` model file (2.x, 3.x or 4.x) into a version-normalised document.
pub fn read_model(path: &Path, opts: &ReadOptions) -> Result<ModelDocument, OsimError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            OsimError::FileNotFound { path: path.to_path_buf(), source: e }
        } else {
            OsimError::Io { path: path.to_path_buf(), action: "reading", source: e }
        }
    })?;
    parse_model(&text, &path.display().to_string(), opts)
}

/// Parse `.osim` text; `source` names it in errors and in [`ModelDocument::source`].
pub fn parse_model(text: &str, source: &str, opts: &ReadOptions) -> Result<ModelDocument, OsimError> {
    let doc = Document::parse(text).map_err(|e| {
        let p = e.pos();
        OsimError::Xml { file: source.to_string(), line: p.row, column: p.col, message: e.to_string() }
    })?;
    let root = doc.root_element();
    let mut ctx = Ctx { doc: &doc, file: source.to_string(), version: 0, diags: Vec::new() };
    if root.tag_name().name() != "OpenSimDocument" {
        return Err(ctx.bad(root, "root element <OpenSimDocument>", format!("<{}>", root.tag_name().name())));
    }
    let version = match root.attribute("Version") {
        None => return Err(ctx.bad(root, "a Version attribute (e.g. 40000)", "none")),
        Some(v) => {
            v.trim().parse::<i32>().map_err(|_| ctx.bad(root, "an integer Version attribute", format!("'{v}'")))?
        }
    };
    if version < 10901 {
        return Err(ctx.unsupported(root, format!("document Version {version} (OpenSim reads only >= 10901)")));
    }
    ctx.version = version;
    let model = child(root, "Model").ok_or_else(|| ctx.missing(root, "Model", "a <Model> element"))?;
    let mut r = Reader {
        ctx,
        frames: HashMap::new(),
        ground: String::new(),
        coords: HashMap::new(),
        wraps: Vec::new(),
        unsupported_wraps: Vec::new(),
    };
    let mut m = r.read(model, source)?;
    m.diagnostics = std::mem::take(&mut r.ctx.diags);
    if opts.strict {
        if let Some(d) = m.diagnostics.iter().find(|d| d.severity == Severity::Warning) {
            return Err(OsimError::Strict { file: source.to_string(), diagnostic: d.clone() });
        }
    }
    if let Some(d) = m.diagnostics.iter().find(|d| d.severity == Severity::Error) {
        return Err(OsimError::Strict { file: source.to_string(), diagnostic: d.clone() });
    }
    Ok(m)
}

/// A frame known by component path.
#[derive(Debug, Clone)]
enum FrameEntry {
    /// The ground frame.
    Ground,
    /// A body frame.
    Body(String),
    /// A PhysicalOffsetFrame: parent reference (path text), its own component path, offset, element.
    Offset { parent: String, own: String, t: [f64; 3], o: [f64; 3], node: NodeId },
}

/// Reader state: context plus the name tables used to resolve references.
struct Reader<'a, 'i> {
    ctx: Ctx<'a, 'i>,
    /// Component path (e.g. `/bodyset/r_humerus`, `/jointset/r_shoulder/ground_offset`) -> frame.
    frames: HashMap<String, FrameEntry>,
    ground: String,
    /// Coordinate name -> owning joint name.
    coords: HashMap<String, String>,
    /// Names of all supported wrap objects.
    wraps: Vec<String>,
    /// Names of wrap objects of unsupported types (ignored with a warning).
    unsupported_wraps: Vec<String>,
}

/// Normalise a component path (absolute, or relative to `owner`); `None` if `..` leaves the root.
fn join_path(owner: &str, reference: &str) -> Option<String> {
    let full = if reference.starts_with('/') { reference.to_string() } else { format!("{owner}/{reference}") };
    let mut parts: Vec<&str> = Vec::new();
    for seg in full.split('/') {
        match seg {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            s => parts.push(s),
        }
    }
    Some(format!("/{}", parts.join("/")))
}

/// Last segment of a path-like reference (`/jointset/r_elbow/r_elbow_flex` -> `r_elbow_flex`).
fn last_segment(s: &str) -> &str {
    s.trim().rsplit('/').next().unwrap_or("")
}

impl<'a, 'i> Reader<'a, 'i> {
    fn read(&mut self, model: N<'a, 'i>, source: &str) -> Res<ModelDocument> {
        // 10600 files keep the sets inside a SimbodyEngine/DynamicsEngine: look there too
        let mut containers = vec![model];
        if let Some(e) = child_any(model, &["SimbodyEngine", "DynamicsEngine"]) {
            containers.push(e);
        }
        let find = |tag: &str| containers.iter().find_map(|c| child(*c, tag));

        let name = name_attr(model).to_string();
        let gravity = match find("gravity") {
            None => [0.0, -9.80665, 0.0],
            Some(g) => {
                let v = self.ctx.numbers_k(g, 3)?;
                [
                    self.ctx.check(g, v[0], Bound::Finite, "m/s^2")?,
                    self.ctx.check(g, v[1], Bound::Finite, "m/s^2")?,
                    self.ctx.check(g, v[2], Bound::Finite, "m/s^2")?,
                ]
            }
        };

        // ground: 4.x <Ground>; before 30501 the Body named "ground"
        let mut ground_wrap_objects = Vec::new();
        self.ground = "ground".to_string();
        let ground_node = find("Ground");
        if let Some(g) = ground_node {
            if let Some(n) = g.attribute("name").filter(|s| !s.trim().is_empty()) {
                self.ground = n.trim().to_string();
            }
            ground_wrap_objects = wrap::read_wrap_objects(&mut self.ctx, g, &mut self.unsupported_wraps)?;
        }
        let legacy_ground = self.ctx.version < 30501 && ground_node.is_none();

        // bodies
        let mut bodies = Vec::new();
        let mut body_nodes = Vec::new();
        if let Some(bs) = find("BodySet") {
            for b in set_items(bs) {
                if b.tag_name().name() != "Body" {
                    self.ctx.warn(b, format!("unsupported body type {} ignored", b.tag_name().name()));
                    continue;
                }
                if legacy_ground && name_attr(b) == "ground" {
                    ground_wrap_objects = wrap::read_wrap_objects(&mut self.ctx, b, &mut self.unsupported_wraps)?;
                    if let Some(j) = child(b, "Joint") {
                        if elements(j).next().is_some() {
                            self.ctx.warn(j, "joint inside the ground body ignored");
                        }
                    }
                    continue;
                }
                let body = self.read_body(b)?;
                if body.name == self.ground || bodies.iter().any(|x: &BodyDoc| x.name == body.name) {
                    return Err(self.ctx.bad(b, "a unique body name", format!("'{}' used twice", body.name)));
                }
                bodies.push(body);
                body_nodes.push(b);
            }
        }
        for w in ground_wrap_objects.iter().chain(bodies.iter().flat_map(|b| b.wrap_objects.iter())) {
            self.wraps.push(w.name.clone());
        }

        // frame registry
        self.frames.insert(format!("/{}", self.ground), FrameEntry::Ground);
        for b in &bodies {
            self.frames.insert(format!("/bodyset/{}", b.name), FrameEntry::Body(b.name.clone()));
        }
        if let Some(g) = ground_node {
            let own = format!("/{}", self.ground);
            self.register_offset_frames(g, "components", &own)?;
        }
        for (b, doc) in body_nodes.iter().zip(bodies.iter()) {
            let own = format!("/bodyset/{}", doc.name);
            self.register_offset_frames(*b, "components", &own)?;
        }
        let joint_set = find("JointSet");
        let joint_nodes: Vec<N> = joint_set.map(set_items).unwrap_or_default();
        for j in &joint_nodes {
            let own = format!("/jointset/{}", name_attr(*j));
            self.register_offset_frames(*j, "frames", &own)?;
        }
        if let Some(cs) = find("ComponentSet") {
            for c in set_items(cs) {
                if c.tag_name().name() == "PhysicalOffsetFrame" {
                    self.register_offset(c, "/componentset")?;
                } else {
                    self.ctx
                        .warn(c, format!("unsupported component {} '{}' ignored", c.tag_name().name(), name_attr(c)));
                }
            }
        }

        // joints: 4.x JointSet, and legacy joints nested in bodies
        let mut joints = Vec::new();
        for j in joint_nodes {
            joints.push(self.read_joint(j, None)?);
        }
        for (b, doc) in body_nodes.iter().zip(bodies.iter()) {
            if let Some(jw) = child(*b, "Joint") {
                if let Some(j) = elements(jw).next() {
                    joints.push(self.read_joint(j, Some(&doc.name))?);
                } else if joint_set.is_none() {
                    self.ctx.warn(*b, format!("body '{}' has no joint", doc.name));
                }
            }
        }
        for j in &joints {
            if joints.iter().filter(|k| k.name == j.name).count() > 1 {
                return Err(OsimError::BadValue {
                    file: self.ctx.file.clone(),
                    line: 0,
                    element: j.path.clone(),
                    expected: "a unique joint name".into(),
                    found: format!("'{}' used twice", j.name),
                });
            }
        }

        // forces
        let mut forces = Vec::new();
        for tag in ["ForceSet", "ActuatorSet"] {
            if let Some(fs) = find(tag) {
                for f in set_items(fs) {
                    if let Some(fd) = self.read_force(f)? {
                        if forces.iter().any(|x: &ForceDoc| x.name() == fd.name()) {
                            return Err(self.ctx.bad(f, "a unique force name", format!("'{}' used twice", fd.name())));
                        }
                        forces.push(fd);
                    }
                }
            }
        }

        // markers: informational; a bad one is skipped with a warning
        let mut markers = Vec::new();
        if let Some(ms) = find("MarkerSet") {
            for mk in set_items(ms) {
                match self.read_marker(mk) {
                    Ok(m) => markers.push(m),
                    Err(e) => self.ctx.warn(mk, format!("marker ignored: {e}")),
                }
            }
        }

        // everything else: unsupported components are listed, display-only content is skipped
        let mut probes = Vec::new();
        for c in containers.iter().flat_map(|c| elements(*c)) {
            let tag = c.tag_name().name();
            match tag {
                "credits"
                | "publications"
                | "length_units"
                | "force_units"
                | "gravity"
                | "Ground"
                | "BodySet"
                | "JointSet"
                | "ForceSet"
                | "ActuatorSet"
                | "MarkerSet"
                | "ComponentSet"
                | "defaults"
                | "SimbodyEngine"
                | "DynamicsEngine"
                | "assembly_accuracy"
                | "VisibleObject"
                | "Appearance"
                | "attached_geometry"
                | "FrameGeometry"
                | "ModelVisualPreferences" => {}
                "ProbeSet" => {
                    for item in set_items(c) {
                        if item.tag_name().name() == "Umberger2010MuscleMetabolicsProbe" {
                            probes.push(crate::force_docs::ProbeDoc::Umberger2010(self.read_umberger_probe(item)?));
                        } else {
                            self.ctx.warn(
                                item,
                                format!("unsupported probe {} '{}' ignored", item.tag_name().name(), name_attr(item)),
                            );
                        }
                    }
                }
                "ConstraintSet" | "ContactGeometrySet" | "ControllerSet" => {
                    for item in set_items(c) {
                        self.ctx.warn(
                            item,
                            format!(
                                "unsupported {} {} '{}' ignored",
                                set_kind(tag),
                                item.tag_name().name(),
                                name_attr(item)
                            ),
                        );
                    }
                }
                _ => self.ctx.warn(c, format!("unknown model element <{tag}> ignored")),
            }
        }

        for b in &bodies {
            if !joints.iter().any(|j| j.child.body == b.name || j.parent.body == b.name) {
                let path = format!("/bodyset/{}", b.name);
                self.ctx.diags.push(Diagnostic {
                    severity: Severity::Warning,
                    element_path: path,
                    line: 0,
                    message: format!("body '{}' is not connected by any joint", b.name),
                });
            }
        }

        Ok(ModelDocument {
            source: source.to_string(),
            version: self.ctx.version,
            name,
            gravity,
            ground_name: self.ground.clone(),
            ground_wrap_objects,
            bodies,
            joints,
            forces,
            markers,
            probes,
            diagnostics: Vec::new(),
        })
    }

    fn read_body(&mut self, b: N<'a, 'i>) -> Res<BodyDoc> {
        let ctx = &self.ctx;
        let name = ctx.required_name(b)?;
        let mass = ctx.f64_or(b, &["mass"], 0.0, Bound::NonNegative, "kg")?;
        let mass_center = ctx.vec_or::<3>(b, &["mass_center"], [0.0; 3], Bound::Finite)?;
        let mut inertia = match ctx.opt_vec::<6>(b, &["inertia"], Bound::Finite)? {
            Some(v) => v,
            None => {
                let mut v = [0.0; 6];
                for (k, tag) in ["inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_xz", "inertia_yz"]
                    .iter()
                    .enumerate()
                {
                    v[k] = ctx.f64_or(b, &[tag], 0.0, Bound::Finite, "kg m^2")?;
                }
                v
            }
        };
        // massless bodies get zero inertia (OpenSim Body::getInertia)
        const SIGNIFICANT: f64 = 1.0e-14;
        if mass <= SIGNIFICANT {
            if inertia != [0.0; 6] {
                self.ctx.warn(b, format!("body '{name}' is massless but has nonzero inertia: inertia reset to zero"));
            }
            inertia = [0.0; 6];
        } else if !valid_inertia(&inertia) {
            let d = (inertia[0] * inertia[0] + inertia[1] * inertia[1] + inertia[2] * inertia[2]).sqrt() / 3f64.sqrt();
            self.ctx.warn(b, format!("body '{name}' has an invalid inertia {inertia:?}: replaced by the spherical inertia {d} (|diag|/sqrt 3)"));
            inertia = [d, d, d, 0.0, 0.0, 0.0];
        }
        let wrap_objects = wrap::read_wrap_objects(&mut self.ctx, b, &mut self.unsupported_wraps)?;
        Ok(BodyDoc { name, mass, mass_center, inertia, wrap_objects })
    }

    /// Register the PhysicalOffsetFrames listed in `<list>` of `owner_node`.
    fn register_offset_frames(&mut self, owner_node: N<'a, 'i>, list: &str, own: &str) -> Res<()> {
        if let Some(fr) = child(owner_node, list) {
            for f in elements(fr) {
                if f.tag_name().name() == "PhysicalOffsetFrame" {
                    self.register_offset(f, own)?;
                } else if list == "components" {
                    self.ctx
                        .warn(f, format!("unsupported component {} '{}' ignored", f.tag_name().name(), name_attr(f)));
                } else {
                    return Err(self.ctx.unsupported(f, format!("joint frame of type {}", f.tag_name().name())));
                }
            }
        }
        Ok(())
    }

    fn register_offset(&mut self, f: N<'a, 'i>, owner: &str) -> Res<()> {
        let name = self.ctx.required_name(f)?;
        let (parent, _) = self
            .socket(f, "parent")
            .ok_or_else(|| self.ctx.missing(f, "socket_parent", "the parent frame of the offset frame"))?;
        let t = self.ctx.vec_or::<3>(f, &["translation"], [0.0; 3], Bound::Finite)?;
        let o = self.ctx.vec_or::<3>(f, &["orientation"], [0.0; 3], Bound::Finite)?;
        let own = format!("{owner}/{name}");
        self.frames.insert(own.clone(), FrameEntry::Offset { parent, own, t, o, node: f.id() });
        Ok(())
    }

    /// Socket text: `<socket_NAME>`, `<socket_NAME_connectee_name>` or `<connectors><*[@name=NAME]><connectee_name>`.
    fn socket(&self, n: N<'a, 'i>, name: &str) -> Option<(String, N<'a, 'i>)> {
        if let Some(c) = child(n, &format!("socket_{name}")) {
            return Some((text(c), c));
        }
        if let Some(c) = child(n, &format!("socket_{name}_connectee_name")) {
            return Some((text(c), c));
        }
        let conns = child(n, "connectors")?;
        let c = elements(conns).find(|c| name_attr(*c) == name)?;
        let cn = child(c, "connectee_name")?;
        Some((text(cn), cn))
    }

    /// Resolve a frame reference (component path, absolute or relative to `owner`) to a body-fixed frame.
    fn resolve_frame(&self, reference: &str, owner: &str, at: N<'a, 'i>) -> Res<FrameDoc> {
        self.resolve_frame_depth(reference, owner, at, 0)
    }

    fn resolve_frame_depth(&self, reference: &str, owner: &str, at: N<'a, 'i>, depth: usize) -> Res<FrameDoc> {
        let reference = reference.trim();
        if depth > 32 {
            return Err(self.ctx.bad(at, "a chain of offset frames ending at a body", "a cycle"));
        }
        let entry = join_path(owner, reference).and_then(|p| self.frames.get(&p)).or_else(|| {
            // fallback of OpenSim's finder: a bare name found uniquely anywhere
            if reference.contains('/') || reference.is_empty() {
                return None;
            }
            let mut hits = self.frames.iter().filter(|(k, _)| last_segment(k) == reference);
            match (hits.next(), hits.next()) {
                (Some((_, e)), None) => Some(e),
                _ => None,
            }
        });
        match entry {
            None => {
                let mut known: Vec<&String> = self.frames.keys().collect();
                known.sort();
                let known: Vec<&str> = known.iter().map(|s| s.as_str()).collect();
                Err(self.ctx.unknown(at, "frame", reference, format!("; known frames: {}", known.join(", "))))
            }
            Some(FrameEntry::Ground) => Ok(FrameDoc::body_frame(&self.ground)),
            Some(FrameEntry::Body(b)) => Ok(FrameDoc::body_frame(b)),
            Some(FrameEntry::Offset { parent, own, t, o, node }) => {
                let pn = self.ctx.doc.get_node(*node).unwrap_or(at);
                let p = self.resolve_frame_depth(parent, own, pn, depth + 1)?;
                let (t, o) = rotation::compose(p.translation, p.orientation, *t, *o);
                Ok(FrameDoc { body: p.body, translation: t, orientation: o })
            }
        }
    }

    /// A body (or ground) by plain name, as in old `<body>` / `<parent_body>` elements.
    fn body_by_name(&self, name: &str, at: N<'a, 'i>) -> Res<FrameDoc> {
        let name = name.trim();
        if name == self.ground || self.frames.contains_key(&format!("/bodyset/{name}")) {
            Ok(FrameDoc::body_frame(name))
        } else {
            let mut known: Vec<&str> = self
                .frames
                .values()
                .filter_map(|e| if let FrameEntry::Body(b) = e { Some(b.as_str()) } else { None })
                .collect();
            known.sort();
            Err(self.ctx.unknown(at, "body", name, format!("; known bodies: {}, {}", self.ground, known.join(", "))))
        }
    }

    /// A coordinate reference (name or path); must exist.
    fn coordinate_ref(&self, reference: &str, at: N<'a, 'i>) -> Res<String> {
        let name = last_segment(reference);
        if self.coords.contains_key(name) {
            Ok(name.to_string())
        } else {
            let mut known: Vec<&str> = self.coords.keys().map(|s| s.as_str()).collect();
            known.sort();
            Err(self.ctx.unknown(
                at,
                "coordinate",
                reference.trim(),
                format!("; known coordinates: {}", known.join(", ")),
            ))
        }
    }

    fn read_marker(&self, mk: N<'a, 'i>) -> Res<MarkerDoc> {
        let name = self.ctx.required_name(mk)?;
        let own = format!("/markerset/{name}");
        let frame = if let Some((r, rn)) = self.socket(mk, "parent_frame") {
            self.resolve_frame(&r, &own, rn)?
        } else if let Some((b, bn)) = self.ctx.opt_text(mk, &["body"]) {
            self.body_by_name(&b, bn)?
        } else {
            return Err(self.ctx.missing(mk, "socket_parent_frame", "the marker's frame"));
        };
        let loc = self.ctx.vec_or::<3>(mk, &["location"], [0.0; 3], Bound::Finite)?;
        let (location, _) = rotation::compose(frame.translation, frame.orientation, loc, [0.0; 3]);
        Ok(MarkerDoc { name, body: frame.body, location })
    }
}

fn set_kind(tag: &str) -> &'static str {
    match tag {
        "ConstraintSet" => "constraint",
        "ContactGeometrySet" => "contact geometry",
        "ControllerSet" => "controller",
        _ => "probe",
    }
}

/// SimTK `Inertia::isValidInertiaMatrix`: non-negative moments obeying the triangle inequality,
/// products bounded by the moments (with a relative slop).
fn valid_inertia(i: &[f64; 6]) -> bool {
    let d = [i[0], i[1], i[2]];
    if d.iter().any(|x| *x < 0.0) {
        return false;
    }
    let slop = (d[0] + d[1] + d[2]).max(1.0) * 1.0e-14;
    if !(d[0] + d[1] + slop >= d[2] && d[0] + d[2] + slop >= d[1] && d[1] + d[2] + slop >= d[0]) {
        return false;
    }
    // products: xy <-> zz, xz <-> yy, yz <-> xx
    let (xy, xz, yz) = (i[3], i[4], i[5]);
    d[0] + slop >= (2.0 * yz).abs() && d[1] + slop >= (2.0 * xz).abs() && d[2] + slop >= (2.0 * xy).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn join_paths() {
        assert_eq!(join_path("/jointset/r_shoulder/ground_offset", "../../../ground").as_deref(), Some("/ground"));
        assert_eq!(
            join_path("/jointset/r_shoulder", "ground_offset").as_deref(),
            Some("/jointset/r_shoulder/ground_offset")
        );
        assert_eq!(join_path("/x", "/bodyset/b").as_deref(), Some("/bodyset/b"));
        assert_eq!(join_path("/x", "../../a"), None);
    }

    #[test]
    fn inertia_validity() {
        assert!(valid_inertia(&[0.01481, 0.004551, 0.013193, 0.0, 0.0, 0.0]));
        assert!(!valid_inertia(&[1.0, 0.1, 0.1, 0.0, 0.0, 0.0]));
        assert!(!valid_inertia(&[1.0, 1.0, 1.0, 0.6, 0.0, 0.0]));
    }
}
