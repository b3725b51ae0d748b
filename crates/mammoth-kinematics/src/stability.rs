//! The force-angle stability measure of sec. 4.2.2 (eqs 4.8-4.12).

use nalgebra::Vector3;

use crate::{ContactSet, KinematicsError, LEG_COUNT, RoverFrames, RoverGeometry};

/// One tip-over axis of the support polygon, from contact `from_leg` to `to_leg` (0-based,
/// counter-clockwise seen from above).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipOverEdge {
    /// The leg whose contact starts the edge.
    pub from_leg: usize,
    /// The leg whose contact ends the edge.
    pub to_leg: usize,
    /// eta: the signed force angle about this edge (rad, eq. 4.10); negative means tipping.
    pub eta: f64,
}

/// The stability of a configuration: beta and each edge's eta.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stability {
    /// beta = min eta (rad, eq. 4.12); below zero the rover tips over.
    pub beta: f64,
    edges: [TipOverEdge; LEG_COUNT],
    edge_count: usize,
}

impl Stability {
    /// The support polygon's edges, counter-clockwise.
    pub fn edges(&self) -> &[TipOverEdge] {
        &self.edges[..self.edge_count]
    }

    /// Whether the weight vector passes inside the support polygon (beta > 0).
    pub fn is_stable(&self) -> bool {
        self.beta > 0.0
    }
}

/// The force-angle measure for contact points `contacts` (leg index, position in I) and a centre
/// of mass, with the weight along -z_I.
///
/// The thesis takes the contacts in leg order (4.8), which is counter-clockwise for every usual
/// stance; here they are ordered as the convex hull of their projection on the ground plane, which
/// is the same polygon then and still the support polygon when legs cross. Two contacts give a
/// line whose two sides make beta <= 0.
pub fn force_angle_stability(
    contacts: &[(usize, Vector3<f64>)],
    com: &Vector3<f64>,
) -> Result<Stability, KinematicsError> {
    let (hull, n) = support_hull(contacts)?;
    let f_g = -Vector3::z();
    let mut edges = [TipOverEdge {
        from_leg: 0,
        to_leg: 0,
        eta: 0.0,
    }; LEG_COUNT];
    let mut beta = f64::INFINITY;
    for i in 0..n {
        let (leg_a, p_a) = hull[i];
        let (leg_b, p_b) = hull[(i + 1) % n];
        let eta = edge_force_angle(&p_a, &p_b, com, &f_g);
        beta = beta.min(eta);
        edges[i] = TipOverEdge {
            from_leg: leg_a,
            to_leg: leg_b,
            eta,
        };
    }
    Ok(Stability {
        beta,
        edges,
        edge_count: n,
    })
}

/// Whether beta >= `beta_min` for `contacts` and `com`: the verdict of
/// [`force_angle_stability`]`(..).beta >= beta_min`, to the bit, but without an arccosine
/// wherever the cosine of an edge's angle is clearly on one side of cos(beta_min), and stopping
/// at the first edge that fails.
pub fn force_angle_holds(
    contacts: &[(usize, Vector3<f64>)],
    com: &Vector3<f64>,
    beta_min: f64,
) -> Result<bool, KinematicsError> {
    let (hull, n) = support_hull(contacts)?;
    // acos falls on [-1, 1], and by at least as much as its argument rises, so a cosine more
    // than BAND below cos(beta_min) has an angle above beta_min by far more than the
    // arccosine's and the cosine's rounding errors (under an ulp each): the shortcut never
    // decides a case that the arccosine would decide the other way. It applies to margins in
    // (0, pi), the angles acos can give.
    const BAND: f64 = 1e-9;
    let cos_min = beta_min.cos();
    let shortcut = beta_min > 0.0 && beta_min < std::f64::consts::PI;
    let f_g = -Vector3::z();
    for i in 0..n {
        let (p_a, p_b) = (hull[i].1, hull[(i + 1) % n].1);
        let holds = match edge_cosine(&p_a, &p_b, com, &f_g) {
            None => 0.0 >= beta_min,
            // beta is a min that passes over a NaN angle.
            Some((c, _)) if c.is_nan() => true,
            Some((c, false)) => -c.acos() >= beta_min,
            Some((c, true)) if shortcut && c <= cos_min - BAND => true,
            Some((c, true)) if shortcut && c >= cos_min + BAND => false,
            Some((c, true)) => c.acos() >= beta_min,
        };
        if !holds {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The clamped cosine of one edge's force angle and the sign mu (true for +1), or `None` when
/// the centre of mass lies on the tip-over axis (eta = 0): eqs (4.8)-(4.11) up to the
/// arccosine.
fn edge_cosine(
    p_a: &Vector3<f64>,
    p_b: &Vector3<f64>,
    com: &Vector3<f64>,
    f_g: &Vector3<f64>,
) -> Option<(f64, bool)> {
    let a_hat = (p_b - p_a).normalize();
    // (4.9): the part of CoM -> contact orthogonal to the edge.
    let r = p_a - com;
    let l = r - a_hat * a_hat.dot(&r);
    let l_norm = l.norm();
    if l_norm < 1e-12 {
        return None;
    }
    let l_hat = l / l_norm;
    Some((
        l_hat.dot(f_g).clamp(-1.0, 1.0),
        l_hat.cross(f_g).dot(&a_hat) > 0.0,
    ))
}

/// eta of one edge from `p_a` to `p_b`: eqs (4.8)-(4.11).
fn edge_force_angle(
    p_a: &Vector3<f64>,
    p_b: &Vector3<f64>,
    com: &Vector3<f64>,
    f_g: &Vector3<f64>,
) -> f64 {
    match edge_cosine(p_a, p_b, com, f_g) {
        // The centre of mass lies on the tip-over axis.
        None => 0.0,
        // (4.10) and the sign of (4.11).
        Some((c, true)) => c.acos(),
        Some((c, false)) => -c.acos(),
    }
}

/// Up to one point per leg (leg index, position in I), the first few of them in use.
type LegPoints = [(usize, Vector3<f64>); LEG_COUNT];

/// The support polygon of 2 to 4 contacts ([`support_polygon`]) and its vertex count.
fn support_hull(contacts: &[(usize, Vector3<f64>)]) -> Result<(LegPoints, usize), KinematicsError> {
    if contacts.len() < 2 || contacts.len() > LEG_COUNT {
        return Err(KinematicsError::TooFewContacts {
            count: contacts.len(),
            needed: 2,
        });
    }
    let mut hull = [(0usize, Vector3::zeros()); LEG_COUNT];
    let n = support_polygon(contacts, &mut hull);
    Ok((hull, n))
}

/// Writes the convex hull of `points` (projected on xy) counter-clockwise into `out`; returns its
/// vertex count. Collinear points keep only the two extremes.
fn support_polygon(
    points: &[(usize, Vector3<f64>)],
    out: &mut [(usize, Vector3<f64>); LEG_COUNT],
) -> usize {
    let n = points.len();
    let centroid = points.iter().map(|p| p.1).sum::<Vector3<f64>>() / n as f64;
    let angle = |p: &Vector3<f64>| (p.y - centroid.y).atan2(p.x - centroid.x);
    // Each point's angle once (a stable sort by the same keys gives the same order as sorting
    // with the angles worked out in every comparison).
    let mut keyed = [(0.0, (0usize, Vector3::zeros())); LEG_COUNT];
    for (k, p) in keyed.iter_mut().zip(points) {
        *k = (angle(&p.1), *p);
    }
    keyed[..n].sort_by(|a, b| a.0.total_cmp(&b.0));
    for (o, k) in out.iter_mut().zip(&keyed[..n]) {
        *o = k.1;
    }
    let cross = |o: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut len = n;
    // Drop reflex or collinear vertices until the polygon is convex (at most two passes for 4).
    while len > 2 {
        let reflex = (0..len).find(|&i| {
            let prev = &out[(i + len - 1) % len].1;
            let next = &out[(i + 1) % len].1;
            cross(prev, &out[i].1, next) <= 1e-12
        });
        match reflex {
            Some(i) => {
                out.copy_within(i + 1..len, i);
                len -= 1;
            }
            None => break,
        }
    }
    // Start at the lowest leg number, so that four legs read 1->2, 2->3, 3->4, 4->1.
    let first = (0..len).min_by_key(|&i| out[i].0).unwrap_or(0);
    out[..len].rotate_left(first);
    len
}

impl RoverGeometry {
    /// beta and each edge's eta for the legs in `contacts` and the centre of mass of A.15.
    pub fn stability(
        &self,
        frames: &RoverFrames,
        contacts: ContactSet,
    ) -> Result<Stability, KinematicsError> {
        self.stability_with_com(frames, contacts, &self.centre_of_mass(frames))
    }

    /// Whether beta >= `beta_min` for the legs in `contacts`: the verdict of
    /// [`RoverGeometry::stability`]`(..).beta >= beta_min`, found faster
    /// ([`force_angle_holds`]).
    pub fn stability_holds(
        &self,
        frames: &RoverFrames,
        contacts: ContactSet,
        beta_min: f64,
    ) -> Result<bool, KinematicsError> {
        let (points, n) = contact_points(frames, contacts);
        force_angle_holds(&points[..n], &self.centre_of_mass(frames), beta_min)
    }

    /// As [`RoverGeometry::stability`] with a given centre of mass.
    pub fn stability_with_com(
        &self,
        frames: &RoverFrames,
        contacts: ContactSet,
        com: &Vector3<f64>,
    ) -> Result<Stability, KinematicsError> {
        let (points, n) = contact_points(frames, contacts);
        force_angle_stability(&points[..n], com)
    }
}

/// The contact points of the legs in `contacts` (leg index, position in I), and how many.
fn contact_points(frames: &RoverFrames, contacts: ContactSet) -> (LegPoints, usize) {
    let mut points = [(0usize, Vector3::zeros()); LEG_COUNT];
    let mut n = 0;
    for leg in contacts.iter() {
        points[n] = (leg, frames.legs[leg].contact.position);
        n += 1;
    }
    (points, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn square(half: f64) -> Vec<(usize, Vector3<f64>)> {
        vec![
            (0, Vector3::new(half, half, 0.0)),
            (1, Vector3::new(-half, half, 0.0)),
            (2, Vector3::new(-half, -half, 0.0)),
            (3, Vector3::new(half, -half, 0.0)),
        ]
    }

    #[test]
    fn centred_mass_over_a_square_gives_atan_of_half_width_over_height() {
        let s = force_angle_stability(&square(0.5), &Vector3::new(0.0, 0.0, 1.0)).unwrap();
        assert!((s.beta - 0.5f64.atan()).abs() < 1e-12);
        assert_eq!(s.edges().len(), 4);
        let order: Vec<_> = s.edges().iter().map(|e| (e.from_leg, e.to_leg)).collect();
        assert_eq!(order, vec![(0, 1), (1, 2), (2, 3), (3, 0)]);
    }

    #[test]
    fn mass_outside_an_edge_is_negative_on_that_edge_only() {
        let s = force_angle_stability(&square(0.5), &Vector3::new(0.8, 0.0, 1.0)).unwrap();
        assert!(s.beta < 0.0);
        let negative: Vec<_> = s.edges().iter().filter(|e| e.eta < 0.0).collect();
        assert_eq!(negative.len(), 1);
        assert_eq!((negative[0].from_leg, negative[0].to_leg), (3, 0));
    }

    #[test]
    fn input_order_does_not_matter_and_inner_points_are_dropped() {
        let mut pts = square(0.5);
        pts.swap(0, 2);
        pts[3].1 = Vector3::new(-0.2, 0.1, 0.0); // inside the triangle of the others
        let s = force_angle_stability(&pts, &Vector3::new(-0.1, 0.1, 1.0)).unwrap();
        assert_eq!(s.edges().len(), 3);
    }

    fn contact_sets() -> impl Strategy<Value = Vec<(usize, Vector3<f64>)>> {
        prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -0.2f64..0.2), 2..=LEG_COUNT).prop_map(
            |ps| {
                ps.into_iter()
                    .enumerate()
                    .map(|(i, (x, y, z))| (i, Vector3::new(x, y, z)))
                    .collect()
            },
        )
    }

    proptest! {
        /// The shortcut gives the full measure's verdict, margins at beta itself and an ulp
        /// either side included, and for margins of either sign.
        #[test]
        fn force_angle_holds_is_the_full_measure_s_verdict(
            contacts in contact_sets(),
            com in (-1.2f64..1.2, -1.2f64..1.2, 0.1f64..1.5),
            beta_min in -1.6f64..1.6,
        ) {
            let com = Vector3::new(com.0, com.1, com.2);
            let beta = force_angle_stability(&contacts, &com).unwrap().beta;
            for m in [beta_min, beta, beta.next_up(), beta.next_down(), beta + 1e-9, beta - 1e-9] {
                prop_assert_eq!(force_angle_holds(&contacts, &com, m).unwrap(), beta >= m, "margin {}", m);
            }
        }
    }

    #[test]
    fn two_contacts_cannot_be_stable_and_one_is_an_error() {
        let pts = &square(0.5)[..2];
        let s = force_angle_stability(pts, &Vector3::new(0.0, 0.0, 1.0)).unwrap();
        assert!(s.beta <= 0.0);
        assert!(force_angle_stability(&pts[..1], &Vector3::zeros()).is_err());
    }
}
