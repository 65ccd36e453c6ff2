//! Triangle-mesh walls: every contact of a sphere with a rigid triangle mesh, each
//! shared edge and vertex counted once, with a feature id per contact.
//!
//! The mesh is given by its vertices and triangles in a **body frame**; a rigid pose
//! (rotation `Q`, origin `o`) places it in the world, `x = o + Q x_b`. It moves
//! kinematically: translation velocity `v` and angular velocity `ω` (world frame)
//! about the origin, so the velocity of its material point `y` is `v + ω × (y − o)`.
//! The triangles are held by a bounding-volume hierarchy (parry's `TriMesh`, body
//! frame); a query moves the sphere centre into the body frame, asks the hierarchy for
//! the triangles whose boxes meet the sphere's box, and projects the centre on each.
//!
//! # Closest point and feature
//!
//! The centre `c` is projected on each candidate triangle `(a, b, c)` by the Voronoi
//! regions of the triangle (vertex, edge, face regions, barycentric tests). The result
//! is the closest point `q` and the feature it lies on: the face (triangle id), an
//! edge (the pair of vertex ids, sorted), or a vertex (its id). On a face the distance
//! is the plane distance `d = |(c − a)·n̂|`, so a flat mesh answers exactly as a plane;
//! otherwise `d = |c − q|`. A sphere of radius `r` touches when `δ = r − d > 0`; the
//! normal `n̂ = (c − q)/d` points from the mesh to the sphere (on a face, `±` the face
//! normal, the side of the sphere: the mesh is a two-sided shell). A centre exactly on
//! the surface (`d = 0`) takes the normal of the triangle that reports it.
//!
//! # Each feature once
//!
//! Contacts are collected per feature key, so the two triangles of a shared edge and
//! the fan of a shared vertex, which all report the same closest point, give **one**
//! contact. Triangles are visited in increasing id so the result does not depend on
//! the hierarchy's order. Then two rules drop the contacts that are not contacts of
//! the surface but only of one triangle's boundary (Kremmer & Favier 2001, Hu et al.
//! 2013; LIGGGHTS counts a contact on an edge once):
//!
//! 1. **Normal cone.** An edge or vertex contact is kept only when its normal lies in
//!    the feature's cone of normals, i.e. the centre is in the feature's Voronoi region
//!    of the whole mesh, not just of the triangle that reported it: for an edge, for
//!    every triangle containing it, `n̂·t̂ ≤ ε` with `t̂` the direction in that triangle
//!    from the edge into it; for a vertex `v`, `n̂·(w − v)/|w − v| ≤ ε` for every vertex
//!    `w` sharing an edge with it (`ε = 1e-9`, rounding of coplanar neighbours). On a
//!    finely faceted convex surface (a drum) a sphere overlaps the edges of several
//!    facets; only the feature under its centre passes this test.
//! 2. **Adjacent face.** An edge contact is dropped when a triangle containing that
//!    edge has a face contact with the same sphere; a vertex contact when a triangle
//!    containing it has a face contact or an edge containing it has a kept edge
//!    contact. This settles ties of rounding on flat shared edges.
//!
//! On a convex part of the mesh this leaves the single true contact (the face when the
//! centre is over a face, the edge or vertex when it is in that feature's region); in a
//! concave valley both faces keep their contacts, as they should. A sphere rolling over
//! a flat shared edge therefore sees one contact with the plane's overlap all the way.
//!
//! # How the engine consumes it
//!
//! [`MeshWall::contacts`] is a pure function of the mesh pose and the sphere. The engine
//! ([`crate::wall::mesh_contacts`]) calls it every step for each sphere listed near the
//! mesh (the mesh box loosened by the radius and the skin, then the nearest-point
//! distance, [`MeshWall::nearest`]), and keeps the tangential history of each contact
//! under the key `(sphere, wall, MeshFeature)`. A contact that moves from a face to its
//! edge or to the next face changes key: the new key takes over the history of the
//! vanished adjacent one (it is the same contact, moved); a key no longer reported and
//! not taken over closes its books and is dropped, as any contact that opens. Each
//! contact goes through the same law as a plane contact (wall radius and mass
//! infinite), with [`MeshContact::velocity`] as the wall velocity.
//!
//! # Checkpoints
//!
//! A mesh serialises as its data ([`MeshWallData`]: vertices, triangles, pose, motion,
//! material, the pose of the last list build); the hierarchy, normals and adjacency are
//! rebuilt on load by [`MeshWall::new`], so a loaded mesh answers bit for bit as the
//! saved one.

use crate::error::{DemError, Result, finite_vec};
use glamx::DVec3;
use nalgebra::{Point3, Rotation3, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Slack of the normal-cone test (dimensionless, on unit vectors).
const CONE_EPS: f64 = 1e-9;

/// The feature of a mesh a contact lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum MeshFeature {
    /// The interior of triangle `id`.
    Face(u32),
    /// The edge between vertices `(a, b)`, `a < b`.
    Edge(u32, u32),
    /// Vertex `id`.
    Vertex(u32),
}

/// A sphere's contact with one feature of a [`MeshWall`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// Overlap `δ = r − d`, m (positive).
    pub overlap: f64,
    /// Unit normal from the mesh towards the sphere (world frame).
    pub normal: Vector3<f64>,
    /// Contact point on the mesh surface (world frame), m.
    pub point: Point3<f64>,
    /// Velocity of the mesh surface at the contact point, m/s.
    pub velocity: Vector3<f64>,
    /// The feature touched.
    pub feature: MeshFeature,
}

/// A rigid, kinematic triangle mesh.
#[derive(Clone, Serialize, Deserialize)]
#[serde(try_from = "MeshWallData", into = "MeshWallData")]
pub struct MeshWall {
    vertices: Vec<Vector3<f64>>,
    triangles: Vec<[u32; 3]>,
    normals: Vec<Vector3<f64>>,
    edge_faces: HashMap<(u32, u32), Vec<u32>>,
    neighbours: Vec<Vec<u32>>,
    bvh: TriMesh,
    extent: f64,
    origin: Vector3<f64>,
    rotation: UnitQuaternion<f64>,
    velocity: Vector3<f64>,
    spin: Vector3<f64>,
    material: usize,
    built_origin: Vector3<f64>,
    built_rotation: UnitQuaternion<f64>,
}

/// The serialised form of a [`MeshWall`]: its data, without the derived hierarchy,
/// normals and adjacency (rebuilt on load).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshWallData {
    /// Vertices, body frame, m.
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles (vertex ids).
    pub triangles: Vec<[u32; 3]>,
    /// Origin of the pose, m.
    pub origin: Vector3<f64>,
    /// Rotation of the pose.
    pub rotation: UnitQuaternion<f64>,
    /// Translation velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity about the origin (world frame), rad/s.
    pub spin: Vector3<f64>,
    /// Material id.
    pub material: usize,
    /// Origin at the last contact-list build, m.
    pub built_origin: Vector3<f64>,
    /// Rotation at the last contact-list build.
    pub built_rotation: UnitQuaternion<f64>,
}

impl From<MeshWall> for MeshWallData {
    fn from(m: MeshWall) -> MeshWallData {
        MeshWallData {
            vertices: m.vertices,
            triangles: m.triangles,
            origin: m.origin,
            rotation: m.rotation,
            velocity: m.velocity,
            spin: m.spin,
            material: m.material,
            built_origin: m.built_origin,
            built_rotation: m.built_rotation,
        }
    }
}

impl TryFrom<MeshWallData> for MeshWall {
    type Error = DemError;
    fn try_from(d: MeshWallData) -> Result<MeshWall> {
        let v = d.vertices.into_iter().map(Point3::from).collect();
        let mut m = MeshWall::new(v, d.triangles, d.material)?;
        finite_vec("mesh.origin", &d.origin)?;
        finite_vec("mesh.velocity", &d.velocity)?;
        finite_vec("mesh.spin", &d.spin)?;
        finite_vec("mesh.built_origin", &d.built_origin)?;
        m.origin = d.origin;
        m.rotation = d.rotation;
        m.velocity = d.velocity;
        m.spin = d.spin;
        m.built_origin = d.built_origin;
        m.built_rotation = d.built_rotation;
        Ok(m)
    }
}

impl PartialEq for MeshWall {
    /// Equal data (the derived hierarchy follows from it).
    fn eq(&self, o: &MeshWall) -> bool {
        self.vertices == o.vertices
            && self.triangles == o.triangles
            && self.origin == o.origin
            && self.rotation == o.rotation
            && self.velocity == o.velocity
            && self.spin == o.spin
            && self.material == o.material
            && self.built_origin == o.built_origin
            && self.built_rotation == o.built_rotation
    }
}

impl std::fmt::Debug for MeshWall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshWall")
            .field("vertices", &self.vertices.len())
            .field("triangles", &self.triangles.len())
            .field("origin", &self.origin)
            .field("rotation", &self.rotation)
            .field("velocity", &self.velocity)
            .field("spin", &self.spin)
            .field("material", &self.material)
            .finish()
    }
}

fn to_glam(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

fn invalid(field: &'static str, value: f64, reason: &'static str) -> DemError {
    DemError::InvalidParameter {
        field,
        value,
        reason,
    }
}

impl MeshWall {
    /// A fixed mesh of `vertices` (m, body frame = world frame at first) and
    /// `triangles` (vertex ids), made of material `material`.
    ///
    /// Errors name the field and carry the offending index as the value: a non-finite
    /// vertex (`mesh.vertices`), a vertex id out of range (`mesh.triangles`), a
    /// triangle with a repeated vertex or zero area (`mesh.triangles`), no triangles.
    pub fn new(
        vertices: Vec<Point3<f64>>,
        triangles: Vec<[u32; 3]>,
        material: usize,
    ) -> Result<MeshWall> {
        if triangles.is_empty() {
            return Err(invalid(
                "mesh.triangles",
                0.0,
                "must hold at least one triangle",
            ));
        }
        if vertices.len() > u32::MAX as usize {
            return Err(invalid(
                "mesh.vertices",
                vertices.len() as f64,
                "too many vertices for 32-bit ids",
            ));
        }
        for (i, v) in vertices.iter().enumerate() {
            if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
                return Err(invalid(
                    "mesh.vertices",
                    i as f64,
                    "vertex (index given) is not finite",
                ));
            }
        }
        let verts: Vec<Vector3<f64>> = vertices.iter().map(|p| p.coords).collect();
        let scale = verts
            .iter()
            .map(|v| v.amax())
            .fold(0.0, f64::max)
            .max(1e-300);
        let mut normals = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            if tri.iter().any(|&k| k as usize >= verts.len()) {
                return Err(invalid(
                    "mesh.triangles",
                    t as f64,
                    "triangle (index given) has a vertex id out of range",
                ));
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(invalid(
                    "mesh.triangles",
                    t as f64,
                    "triangle (index given) repeats a vertex",
                ));
            }
            let [a, b, c] = tri.map(|k| verts[k as usize]);
            let n = (b - a).cross(&(c - a));
            let len = n.norm();
            // Zero area to rounding at the mesh's own scale.
            if len.is_nan() || len <= 1e-14 * scale * scale {
                return Err(invalid(
                    "mesh.triangles",
                    t as f64,
                    "triangle (index given) is degenerate (zero area)",
                ));
            }
            normals.push(n / len);
        }
        let mut edge_faces: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); verts.len()];
        for (t, tri) in triangles.iter().enumerate() {
            for (i, j) in [(0, 1), (1, 2), (2, 0)] {
                let (a, b) = (tri[i].min(tri[j]), tri[i].max(tri[j]));
                edge_faces.entry((a, b)).or_default().push(t as u32);
                for (p, q) in [(a, b), (b, a)] {
                    let list = &mut neighbours[p as usize];
                    if !list.contains(&q) {
                        list.push(q);
                    }
                }
            }
        }
        let extent = verts.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let bvh = TriMesh::new(verts.iter().map(to_glam).collect(), triangles.clone())
            .map_err(|_| invalid("mesh.triangles", triangles.len() as f64, "rejected"))?;
        Ok(MeshWall {
            vertices: verts,
            triangles,
            normals,
            edge_faces,
            neighbours,
            bvh,
            extent,
            origin: Vector3::zeros(),
            rotation: UnitQuaternion::identity(),
            velocity: Vector3::zeros(),
            spin: Vector3::zeros(),
            material,
            built_origin: Vector3::zeros(),
            built_rotation: UnitQuaternion::identity(),
        })
    }

    /// The closed polyhedral shell of a drum: the mantle of the cylinder of radius
    /// `radius` (m) and width `width` (m) about `axis` through `centre`, with
    /// `around` facets around (the vertices on the circle, an inscribed polygon) and
    /// `across` facets along the axis (each quad split in two), and the two flat end
    /// caps as fans about their centres. Outward normals.
    ///
    /// Facet error: the mantle lies inside the circle by at most the sagitta
    /// `R (1 − cos(π/N))` (at a facet's centre line; zero on its edges), so a sphere
    /// pressed on it overlaps it by up to that much less than the analytic drum.
    pub fn drum(
        centre: Point3<f64>,
        axis: Vector3<f64>,
        radius: f64,
        width: f64,
        around: usize,
        across: usize,
        material: usize,
    ) -> Result<MeshWall> {
        finite_vec("drum.centre", &centre.coords)?;
        finite_vec("drum.axis", &axis)?;
        let len = axis.norm();
        if len.is_nan() || len <= 0.0 {
            return Err(invalid("drum.axis", len, "must have a positive length"));
        }
        if !(radius.is_finite() && radius > 0.0) {
            return Err(invalid(
                "drum.radius",
                radius,
                "must be finite and positive",
            ));
        }
        if !(width.is_finite() && width > 0.0) {
            return Err(invalid("drum.width", width, "must be finite and positive"));
        }
        if !(3..=1 << 20).contains(&around) {
            return Err(invalid("drum.around", around as f64, "must be in 3..=2^20"));
        }
        if !(1..=1 << 12).contains(&across) {
            return Err(invalid("drum.across", across as f64, "must be in 1..=4096"));
        }
        let a = axis / len;
        let seed = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = a.cross(&seed).normalize();
        let e2 = a.cross(&e1);
        let mut v = Vec::with_capacity(around * (across + 1) + 2);
        for j in 0..=across {
            let s = -0.5 * width + width * j as f64 / across as f64;
            for i in 0..around {
                let phi = std::f64::consts::TAU * i as f64 / around as f64;
                let p = centre.coords + s * a + radius * (phi.cos() * e1 + phi.sin() * e2);
                v.push(Point3::from(p));
            }
        }
        let id = |i: usize, j: usize| (j * around + i % around) as u32;
        let mut t = Vec::with_capacity(2 * around * (across + 1));
        for j in 0..across {
            for i in 0..around {
                // (e1, e2, a) is right-handed: counter-clockwise about a is outward
                // for (ring j, i) → (ring j, i+1) → (ring j+1, i+1).
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let lo = v.len() as u32;
        v.push(Point3::from(centre.coords - 0.5 * width * a));
        let hi = v.len() as u32;
        v.push(Point3::from(centre.coords + 0.5 * width * a));
        for i in 0..around {
            t.push([lo, id(i + 1, 0), id(i, 0)]);
            t.push([hi, id(i, across), id(i + 1, across)]);
        }
        MeshWall::new(v, t, material)
    }

    /// The same mesh placed at pose (`origin`, `rotation`): `x = origin + Q x_body`.
    pub fn with_pose(
        mut self,
        origin: Point3<f64>,
        rotation: UnitQuaternion<f64>,
    ) -> Result<MeshWall> {
        finite_vec("mesh.origin", &origin.coords)?;
        let q = rotation.quaternion();
        if !(q.w.is_finite() && q.i.is_finite() && q.j.is_finite() && q.k.is_finite()) {
            return Err(invalid("mesh.rotation", f64::NAN, "must be finite"));
        }
        self.origin = origin.coords;
        self.rotation = rotation;
        self.built_origin = self.origin;
        self.built_rotation = rotation;
        Ok(self)
    }

    /// The same mesh translating with velocity `v` (m/s).
    pub fn with_velocity(mut self, v: Vector3<f64>) -> Result<MeshWall> {
        self.velocity = finite_vec("mesh.velocity", &v)?;
        Ok(self)
    }

    /// The same mesh spinning with angular velocity `w` (rad/s, world frame) about
    /// its origin.
    pub fn with_spin(mut self, w: Vector3<f64>) -> Result<MeshWall> {
        self.spin = finite_vec("mesh.spin", &w)?;
        Ok(self)
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len()
    }
    /// Vertices, body frame, m.
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }
    /// Triangles (vertex ids).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Origin of the pose, m.
    pub fn origin(&self) -> Point3<f64> {
        Point3::from(self.origin)
    }
    /// Rotation of the pose.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        self.rotation
    }
    /// Material id.
    pub fn material(&self) -> usize {
        self.material
    }
    /// Translation velocity of the origin, m/s.
    pub fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }
    /// Angular velocity about the origin (world frame), rad/s.
    pub fn spin(&self) -> Vector3<f64> {
        self.spin
    }
    /// Sets the translation velocity (m/s; the engine's force-driven motion,
    /// [`crate::wall::motion`], writes its free components here every step).
    pub(crate) fn set_spin(&mut self, w: Vector3<f64>) {
        self.spin = w;
    }
    /// Moves the mesh by `d` (m) at once (a scripted teleport, not a motion).
    pub(crate) fn translate(&mut self, d: &Vector3<f64>) {
        self.origin += d;
    }
    pub(crate) fn set_velocity(&mut self, v: Vector3<f64>) {
        self.velocity = v;
    }

    /// The vertex ids of a feature (a face has three, an edge two, a vertex one).
    pub(crate) fn feature_vertices(&self, f: MeshFeature) -> ([u32; 3], usize) {
        match f {
            MeshFeature::Face(t) => (self.triangles[t as usize], 3),
            MeshFeature::Edge(a, b) => ([a, b, b], 2),
            MeshFeature::Vertex(v) => ([v, v, v], 1),
        }
    }

    /// Whether two features share a vertex (the contact can pass from one to the other
    /// as a sphere moves continuously over the surface).
    pub(crate) fn adjacent(&self, f: MeshFeature, g: MeshFeature) -> bool {
        let (a, na) = self.feature_vertices(f);
        let (b, nb) = self.feature_vertices(g);
        a[..na].iter().any(|x| b[..nb].contains(x))
    }

    /// The world-frame bounding box `(lo, hi)` of the mesh at its current pose, m (the
    /// body-frame box of its hierarchy, rotated and re-boxed).
    pub fn world_box(&self) -> (Vector3<f64>, Vector3<f64>) {
        let b = self.bvh.local_aabb();
        let (mn, mx) = (
            Vector3::new(b.mins.x, b.mins.y, b.mins.z),
            Vector3::new(b.maxs.x, b.maxs.y, b.maxs.z),
        );
        let rot: Rotation3<f64> = self.rotation.to_rotation_matrix();
        let (mut lo, mut hi) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        for k in 0..8 {
            let c = Vector3::from_fn(|a, _| if k >> a & 1 == 0 { mn[a] } else { mx[a] });
            let y = self.origin + rot * c;
            lo = lo.inf(&y);
            hi = hi.sup(&y);
        }
        (lo, hi)
    }

    /// The nearest point of the surface to `centre` (world, m), the unsigned distance
    /// to it (m; the mesh is a two-sided shell) and the velocity of the surface there.
    pub fn nearest(&self, centre: &Point3<f64>) -> (Point3<f64>, f64, Vector3<f64>) {
        let rot: Rotation3<f64> = self.rotation.to_rotation_matrix();
        let c = rot.inverse() * (centre.coords - self.origin);
        let proj = self.bvh.project_local_point(to_glam(&c), false);
        let q = Vector3::new(proj.point.x, proj.point.y, proj.point.z);
        let y = Point3::from(self.origin + rot * q);
        (y, (c - q).norm(), self.surface_velocity(&y))
    }

    /// Velocity of the mesh's material point at `y` (world, m): `v + ω × (y − o)`.
    pub fn surface_velocity(&self, y: &Point3<f64>) -> Vector3<f64> {
        self.velocity + self.spin.cross(&(y.coords - self.origin))
    }

    /// Moves the mesh by its prescribed motion over `dt` (s): the origin by `v dt`, the
    /// rotation by the exact rotation `exp(ω dt)` about the origin.
    pub fn advance(&mut self, dt: f64) {
        self.origin += self.velocity * dt;
        let turn = UnitQuaternion::from_scaled_axis(self.spin * dt);
        self.rotation = turn * self.rotation;
    }

    /// An upper bound on the distance (m) any point of the mesh has moved since
    /// [`MeshWall::mark_built`]: `|Δo| + 2 sin(θ/2) max|x_body|`, θ the angle turned.
    pub fn travel(&self) -> f64 {
        let turn = self.rotation * self.built_rotation.inverse();
        let chord = 2.0 * (0.5 * turn.angle()).sin() * self.extent;
        (self.origin - self.built_origin).norm() + chord
    }

    /// Records the current pose as the one the contact list was built at.
    pub fn mark_built(&mut self) {
        self.built_origin = self.origin;
        self.built_rotation = self.rotation;
    }

    /// Every contact of the sphere of radius `radius` (m) centred at `centre` (m)
    /// with the mesh, one per touched feature after the rule of the module docs,
    /// in increasing feature order. Empty for a non-finite or non-positive radius.
    pub fn contacts(&self, centre: &Point3<f64>, radius: f64) -> Vec<MeshContact> {
        let mut out = Vec::new();
        self.contacts_into(centre, radius, &mut out);
        out
    }

    /// As [`MeshWall::contacts`], into a caller buffer (cleared first).
    pub fn contacts_into(&self, centre: &Point3<f64>, radius: f64, out: &mut Vec<MeshContact>) {
        out.clear();
        let finite_centre = centre.x.is_finite() && centre.y.is_finite() && centre.z.is_finite();
        if !(radius.is_finite() && radius > 0.0 && finite_centre) {
            return;
        }
        let rot: Rotation3<f64> = self.rotation.to_rotation_matrix();
        let c = rot.inverse() * (centre.coords - self.origin);
        let r3 = Vector3::repeat(radius);
        let aabb = Aabb::new(to_glam(&(c - r3)), to_glam(&(c + r3)));
        let mut cand: Vec<u32> = self.bvh.bvh().intersect_aabb(&aabb).collect();
        cand.sort_unstable();
        // Body-frame candidates: (feature, overlap, normal, point).
        let mut found: Vec<(MeshFeature, f64, Vector3<f64>, Vector3<f64>)> = Vec::new();
        for t in cand {
            let Some(tri) = self.triangles.get(t as usize) else {
                continue;
            };
            let (q, feature, d, n) = self.closest_on(t, tri, &c);
            let overlap = radius - d;
            if overlap > 0.0 && !found.iter().any(|f| f.0 == feature) && self.in_cone(feature, &n) {
                found.push((feature, overlap, n, q));
            }
        }
        let has_face_with = |ids: &[u32]| {
            found.iter().any(|f| match f.0 {
                MeshFeature::Face(t) => {
                    let tri = self.triangles[t as usize];
                    ids.iter().all(|k| tri.contains(k))
                }
                _ => false,
            })
        };
        let keep: Vec<bool> = found
            .iter()
            .map(|f| match f.0 {
                MeshFeature::Face(_) => true,
                MeshFeature::Edge(a, b) => !has_face_with(&[a, b]),
                MeshFeature::Vertex(v) => {
                    !has_face_with(&[v])
                        && !found.iter().any(|g| match g.0 {
                            MeshFeature::Edge(a, b) => {
                                (a == v || b == v) && !has_face_with(&[a, b])
                            }
                            _ => false,
                        })
                }
            })
            .collect();
        for (f, k) in found.iter().zip(keep) {
            if k {
                let point = Point3::from(self.origin + rot * f.3);
                out.push(MeshContact {
                    overlap: f.1,
                    normal: rot * f.2,
                    point,
                    velocity: self.surface_velocity(&point),
                    feature: f.0,
                });
            }
        }
        out.sort_by_key(|x| x.feature);
    }

    /// Whether the normal `n` (body frame) of a contact on `feature` lies in the
    /// feature's cone of normals (rule 1 of the module docs). Faces always pass.
    fn in_cone(&self, feature: MeshFeature, n: &Vector3<f64>) -> bool {
        match feature {
            MeshFeature::Face(_) => true,
            MeshFeature::Edge(a, b) => {
                let (pa, pb) = (self.vertices[a as usize], self.vertices[b as usize]);
                let e = (pb - pa).normalize();
                self.edge_faces.get(&(a, b)).is_none_or(|faces| {
                    faces.iter().all(|&t| {
                        let tri = self.triangles[t as usize];
                        let third = tri.iter().copied().find(|&k| k != a && k != b);
                        third.is_none_or(|k| {
                            let w = self.vertices[k as usize] - pa;
                            let into = w - w.dot(&e) * e;
                            let len = into.norm();
                            len <= 0.0 || n.dot(&into) <= CONE_EPS * len
                        })
                    })
                })
            }
            MeshFeature::Vertex(v) => {
                let pv = self.vertices[v as usize];
                self.neighbours[v as usize].iter().all(|&w| {
                    let d = self.vertices[w as usize] - pv;
                    n.dot(&d) <= CONE_EPS * d.norm()
                })
            }
        }
    }

    /// Closest point of triangle `t` to `p` (body frame): point, feature, distance and
    /// unit normal towards `p` (Voronoi regions, Ericson 2005 §5.1.5).
    fn closest_on(
        &self,
        t: u32,
        tri: &[u32; 3],
        p: &Vector3<f64>,
    ) -> (Vector3<f64>, MeshFeature, f64, Vector3<f64>) {
        let [ia, ib, ic] = *tri;
        let (a, b, c) = (
            self.vertices[ia as usize],
            self.vertices[ib as usize],
            self.vertices[ic as usize],
        );
        let edge = |i: u32, j: u32| MeshFeature::Edge(i.min(j), i.max(j));
        let point_result = |q: Vector3<f64>, f: MeshFeature| {
            let dv = p - q;
            let d = dv.norm();
            let n = if d > 0.0 {
                dv / d
            } else {
                self.normals[t as usize]
            };
            (q, f, d, n)
        };
        let ab = b - a;
        let ac = c - a;
        let ap = p - a;
        let d1 = ab.dot(&ap);
        let d2 = ac.dot(&ap);
        if d1 <= 0.0 && d2 <= 0.0 {
            return point_result(a, MeshFeature::Vertex(ia));
        }
        let bp = p - b;
        let d3 = ab.dot(&bp);
        let d4 = ac.dot(&bp);
        if d3 >= 0.0 && d4 <= d3 {
            return point_result(b, MeshFeature::Vertex(ib));
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            let v = d1 / (d1 - d3);
            return point_result(a + v * ab, edge(ia, ib));
        }
        let cp = p - c;
        let d5 = ab.dot(&cp);
        let d6 = ac.dot(&cp);
        if d6 >= 0.0 && d5 <= d6 {
            return point_result(c, MeshFeature::Vertex(ic));
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            let w = d2 / (d2 - d6);
            return point_result(a + w * ac, edge(ia, ic));
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            return point_result(b + w * (c - b), edge(ib, ic));
        }
        // Face: the plane distance, exact for a flat mesh.
        let nf = self.normals[t as usize];
        let h = ap.dot(&nf);
        let n = if h >= 0.0 { nf } else { -nf };
        (p - h * nf, MeshFeature::Face(t), h.abs(), n)
    }
}

impl super::Wall for MeshWall {
    /// The nearest point of the mesh ([`MeshWall::nearest`]): unsigned distance, normal
    /// from the centre towards it. Used for the candidate search; the forces use every
    /// contact ([`MeshWall::contacts_into`]).
    fn probe(&self, centre: &Vector3<f64>) -> super::WallProbe {
        let (y, d, velocity) = self.nearest(&Point3::from(*centre));
        let normal = if d > 0.0 {
            (y.coords - centre) / d
        } else {
            -Vector3::z()
        };
        super::WallProbe {
            distance: d,
            normal,
            velocity,
        }
    }
    fn advance(&mut self, dt: f64) {
        MeshWall::advance(self, dt);
    }
    fn travel(&self) -> f64 {
        MeshWall::travel(self)
    }
    fn mark_built(&mut self) {
        MeshWall::mark_built(self);
    }
    fn material(&self) -> usize {
        self.material
    }
}
