//! `mammoth kin`: the kinematic model from the command line. Angles in degrees and lengths in
//! metres at the flags; JSON in SI except where a name says `_deg` or `_mm`.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use mammoth_kinematics::{
    BodyPose, ContactSet, Frame, JACOBIAN_COLUMNS, LEG_COUNT, LegPoint, RoverGeometry, RoverState,
};
use serde::Serialize;

use super::list_arg;

/// Arguments of `mammoth kin`.
#[derive(Debug, Args)]
pub struct KinArgs {
    /// What to compute.
    #[command(subcommand)]
    pub command: KinCommand,
}

/// The `kin` subcommands.
#[derive(Debug, Subcommand)]
pub enum KinCommand {
    /// Forward kinematics: every leg's frames H, U, Lo, S, A, C in the inertial frame, the centre
    /// of mass and the force-angle stability (beta, and eta per support-polygon edge).
    Fk(FkArgs),
    /// The 6 x 10 Jacobian of one leg's contact frame C (or steering frame S) by recursive
    /// kinematic propagation; rows v_x, v_y, v_z, w_x, w_y, w_z; columns
    /// x, y, z, roll, pitch, yaw, q_h, q_u, q_s, delta.
    Jacobian(JacobianArgs),
    /// Thigh actuator stroke <-> upper-thigh angle (App. A.5, eq. A.18 and its inverse).
    Stroke(StrokeArgs),
    /// Mobility m_r = dim(q-dot) - rank(Omega) for a set of legs in contact (eqs 4.24-4.25).
    Mobility(MobilityArgs),
}

/// A list of leg numbers given to `--contacts`.
#[derive(Clone, Debug)]
pub struct LegList(Vec<usize>);

fn parse_pose(text: &str) -> Result<[f64; 6], String> {
    list_arg::numbers::<6>(text)
}

/// A limit in degrees, rounded to 1e-9 deg so that `--hips 135` is not refused by a last bit.
fn limit_deg(rad: f64) -> f64 {
    (rad.to_degrees() * 1e9).round() / 1e9
}

/// The rover `mammoth kin` evaluates: MAMMOTH.
fn rover() -> RoverGeometry {
    RoverGeometry::mammoth()
}

fn parse_hips(text: &str) -> Result<[f64; 4], String> {
    let l = rover().limits;
    list_arg::degrees_within(text, limit_deg(l.hip_min), limit_deg(l.hip_max), "the hip")
}

fn parse_thighs(text: &str) -> Result<[f64; 4], String> {
    let l = rover().limits;
    let (lo, hi) = (limit_deg(l.thigh_min), limit_deg(l.thigh_max));
    list_arg::degrees_within(text, lo, hi, "the thigh")
}

fn parse_steer(text: &str) -> Result<[f64; 4], String> {
    list_arg::numbers::<4>(text)
}

fn parse_legs(text: &str) -> Result<LegList, String> {
    list_arg::legs(text).map(LegList)
}

/// The rover configuration shared by `fk`, `jacobian` and `mobility`.
#[derive(Debug, Args)]
pub struct ConfigurationArgs {
    /// Body pose: x, y, z (m) and roll, pitch, yaw (deg, XYZ Euler convention of App. A.4).
    #[arg(long, value_name = "X,Y,Z,ROLL,PITCH,YAW", value_parser = parse_pose,
          allow_hyphen_values = true, default_value = "4.5,4.0,0.7,0,0,0")]
    pub pose: [f64; 6],
    /// Hip angles q_H of legs 1-4 (deg, within +-135).
    #[arg(long, value_name = "H1,H2,H3,H4", value_parser = parse_hips,
          allow_hyphen_values = true, default_value = "0,0,0,0")]
    pub hips: [f64; 4],
    /// Upper-thigh angles q_U of legs 1-4 (deg, within -24..65; the lower thigh follows as
    /// q_Lo = -q_U). Without it, each thigh is solved to put its wheel on flat ground at z = 0.
    #[arg(long, value_name = "U1,U2,U3,U4", value_parser = parse_thighs, allow_hyphen_values = true)]
    pub thighs: Option<[f64; 4]>,
    /// Steering angles q_S of legs 1-4 (deg).
    #[arg(long, value_name = "S1,S2,S3,S4", value_parser = parse_steer,
          allow_hyphen_values = true, default_value = "0,0,0,0")]
    pub steer: [f64; 4],
    /// Legs whose wheels touch the ground, numbered 1-4 counter-clockwise from front left.
    #[arg(long, value_name = "LEGS", value_parser = parse_legs, default_value = "1,2,3,4")]
    pub contacts: LegList,
}

impl ConfigurationArgs {
    /// The rover state and contact set these flags describe.
    fn state(&self, g: &RoverGeometry) -> Result<(RoverState, ContactSet)> {
        let p = self.pose;
        let pose = BodyPose::new(
            p[0],
            p[1],
            p[2],
            p[3].to_radians(),
            p[4].to_radians(),
            p[5].to_radians(),
        );
        let mut state = RoverState::uniform(pose, 0.0, 0.0);
        for (leg, joints) in state.legs.iter_mut().enumerate() {
            joints.hip = self.hips[leg].to_radians();
            joints.steer = self.steer[leg].to_radians();
        }
        match self.thighs {
            Some(thighs) => {
                for (joints, t) in state.legs.iter_mut().zip(thighs) {
                    joints.thigh = t.to_radians();
                }
            }
            None => {
                let hips = state.legs.map(|l| l.hip);
                let steer = state.legs.map(|l| l.steer);
                let solved = g
                    .solve_thighs_on_terrain(&pose, hips, steer, |_, _| 0.0)
                    .context("--pose: no thigh angles put the wheels on the ground at z = 0 (give --thighs)")?;
                for (joints, s) in state.legs.iter_mut().zip(solved) {
                    joints.thigh = s.thigh;
                    joints.contact_angle = s.contact_angle;
                }
            }
        }
        let contacts = ContactSet::from_leg_numbers(&self.contacts.0)?;
        Ok((state, contacts))
    }
}

/// Arguments of `mammoth kin fk`.
#[derive(Debug, Args)]
pub struct FkArgs {
    #[command(flatten)]
    pub config: ConfigurationArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Which frame of the leg `kin jacobian` maps to.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum JacobianFrame {
    /// The wheel-ground contact frame C_i.
    C,
    /// The steering frame S_i (eq. 4.22).
    S,
}

/// Arguments of `mammoth kin jacobian`.
#[derive(Debug, Args)]
pub struct JacobianArgs {
    #[command(flatten)]
    pub config: ConfigurationArgs,
    /// The leg (1-4).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=4))]
    pub leg: u8,
    /// The frame the Jacobian maps to.
    #[arg(long, value_enum, default_value = "c")]
    pub frame: JacobianFrame,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `mammoth kin stroke`.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["thigh_deg", "stroke_mm"])))]
pub struct StrokeArgs {
    /// Upper-thigh angle q_U (deg, within -24..65) to convert to actuator stroke.
    #[arg(long, allow_hyphen_values = true)]
    pub thigh_deg: Option<f64>,
    /// Actuator stroke q_Th (mm) to convert to upper-thigh angle.
    #[arg(long, allow_hyphen_values = true)]
    pub stroke_mm: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `mammoth kin mobility`.
#[derive(Debug, Args)]
pub struct MobilityArgs {
    #[command(flatten)]
    pub config: ConfigurationArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Run `mammoth kin`.
pub fn run(args: &KinArgs) -> Result<ExitCode> {
    let g = rover();
    let text = match &args.command {
        KinCommand::Fk(a) => fk(&g, a)?,
        KinCommand::Jacobian(a) => jacobian(&g, a)?,
        KinCommand::Stroke(a) => stroke(&g, a)?,
        KinCommand::Mobility(a) => mobility(&g, a)?,
    };
    // Everything is computed before anything is printed: an error leaves stdout empty.
    print!("{text}");
    Ok(ExitCode::SUCCESS)
}

#[derive(Serialize)]
struct FrameJson {
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
}

impl From<&Frame> for FrameJson {
    fn from(f: &Frame) -> Self {
        let r = &f.rotation;
        Self {
            position: [f.position.x, f.position.y, f.position.z],
            rotation: std::array::from_fn(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
        }
    }
}

/// One leg's frames in chain order, under their thesis names.
#[derive(Serialize)]
struct LegFramesJson {
    #[serde(rename = "H")]
    hip: FrameJson,
    #[serde(rename = "U")]
    upper_thigh: FrameJson,
    #[serde(rename = "Lo")]
    lower_thigh: FrameJson,
    #[serde(rename = "S")]
    steering: FrameJson,
    #[serde(rename = "A")]
    wheel: FrameJson,
    #[serde(rename = "C")]
    contact: FrameJson,
}

#[derive(Serialize)]
struct LegJson {
    leg: usize,
    frames: LegFramesJson,
}

#[derive(Serialize)]
struct FkJson {
    body: FrameJson,
    legs: Vec<LegJson>,
    com: [f64; 3],
    contacts: Vec<usize>,
    /// null with fewer than two legs in contact.
    beta_deg: Option<f64>,
    eta_deg: Vec<f64>,
    /// Each eta's support-polygon edge, as [from leg, to leg].
    edges: Vec<[usize; 2]>,
}

fn fk(g: &RoverGeometry, args: &FkArgs) -> Result<String> {
    let (state, contacts) = args.config.state(g)?;
    let eval = g.evaluate(&state, contacts);
    let legs = eval
        .frames
        .legs
        .iter()
        .enumerate()
        .map(|(i, leg)| LegJson {
            leg: i + 1,
            frames: LegFramesJson {
                hip: (&leg.hip).into(),
                upper_thigh: (&leg.upper_thigh).into(),
                lower_thigh: (&leg.lower_thigh).into(),
                steering: (&leg.steering).into(),
                wheel: (&leg.wheel).into(),
                contact: (&leg.contact).into(),
            },
        })
        .collect();
    let c = eval.centre_of_mass;
    let edges = eval.stability.as_ref().map(|s| s.edges()).unwrap_or(&[]);
    let out = FkJson {
        body: FrameJson::from(&eval.frames.body),
        legs,
        com: [c.x, c.y, c.z],
        contacts: contacts.iter().map(|i| i + 1).collect(),
        beta_deg: eval.stability.as_ref().map(|s| s.beta.to_degrees()),
        eta_deg: edges.iter().map(|e| e.eta.to_degrees()).collect(),
        edges: edges
            .iter()
            .map(|e| [e.from_leg + 1, e.to_leg + 1])
            .collect(),
    };
    if args.json {
        return Ok(serde_json::to_string(&out)? + "\n");
    }
    let mut t = String::new();
    writeln!(t, "leg  frame     x [m]     y [m]     z [m]")?;
    for (i, leg) in eval.frames.legs.iter().enumerate() {
        for (name, f) in leg.named() {
            // Rounded first so that -1e-17 prints as 0.0000, not -0.0000 (+ 0.0 clears -0.0).
            let p = f.position.map(|v| (v * 1e4).round() / 1e4 + 0.0);
            writeln!(
                t,
                "{:>3}  {name:<5} {:>9.4} {:>9.4} {:>9.4}",
                i + 1,
                p.x,
                p.y,
                p.z
            )?;
        }
    }
    writeln!(t, "centre of mass  {:.4} {:.4} {:.4} m", c.x, c.y, c.z)?;
    match out.beta_deg {
        Some(beta) => {
            writeln!(t, "beta {beta:.2} deg with legs {contacts} in contact")?;
            for (e, eta) in out.edges.iter().zip(&out.eta_deg) {
                writeln!(t, "  edge {} -> {}: eta {eta:.2} deg", e[0], e[1])?;
            }
        }
        None => writeln!(t, "beta undefined: fewer than two legs in contact")?,
    }
    Ok(t)
}

#[derive(Serialize)]
struct JacobianJson {
    leg: u8,
    frame: &'static str,
    rows: usize,
    columns: [&'static str; 10],
    data: Vec<Vec<f64>>,
}

fn jacobian(g: &RoverGeometry, args: &JacobianArgs) -> Result<String> {
    let (state, _) = args.config.state(g)?;
    let frames = g.forward_kinematics(&state);
    let (point, name) = match args.frame {
        JacobianFrame::C => (LegPoint::Contact, "C"),
        JacobianFrame::S => (LegPoint::Steering, "S"),
    };
    let leg = usize::from(args.leg) - 1;
    let j = g.leg_jacobian(&state, &frames, leg, point);
    let out = JacobianJson {
        leg: args.leg,
        frame: name,
        rows: 6,
        columns: JACOBIAN_COLUMNS,
        data: (0..6).map(|r| j.row(r).iter().copied().collect()).collect(),
    };
    if args.json {
        return Ok(serde_json::to_string(&out)? + "\n");
    }
    let mut t = format!(
        "J_{name}{}^I (rows linear then angular velocity, in I)\n   ",
        args.leg
    );
    for c in JACOBIAN_COLUMNS {
        write!(t, " {c:>8}")?;
    }
    t.push('\n');
    for (r, row) in ["v_x", "v_y", "v_z", "w_x", "w_y", "w_z"]
        .iter()
        .zip(&out.data)
    {
        write!(t, "{r}")?;
        for v in row {
            write!(t, " {v:>8.4}")?;
        }
        t.push('\n');
    }
    Ok(t)
}

#[derive(Serialize)]
struct StrokeJson {
    thigh_deg: f64,
    stroke_mm: f64,
}

fn stroke(g: &RoverGeometry, args: &StrokeArgs) -> Result<String> {
    let t = &g.thigh_triangle;
    let (lo, hi) = (g.limits.thigh_min, g.limits.thigh_max);
    let (s_lo, s_hi) = g.thigh_stroke_range();
    let (s_lo, s_hi) = (s_lo * 1e3, s_hi * 1e3);
    let out = match (args.thigh_deg, args.stroke_mm) {
        (Some(a), _) => {
            let (lo_deg, hi_deg) = (limit_deg(lo), limit_deg(hi));
            if !a.is_finite() || !(lo_deg..=hi_deg).contains(&a) {
                bail!("--thigh-deg {a} is outside the thigh's limits {lo_deg}..{hi_deg} deg");
            }
            StrokeJson {
                thigh_deg: a,
                stroke_mm: t.stroke_from_angle(a.to_radians()) * 1e3,
            }
        }
        (None, Some(s)) => {
            if !s.is_finite() || !(s_lo..=s_hi).contains(&s) {
                bail!(
                    "--stroke-mm {s} is outside the actuator's stroke {s_lo:.2}..{s_hi:.2} mm between the thigh's hard stops"
                );
            }
            StrokeJson {
                thigh_deg: t.angle_from_stroke(s * 1e-3)?.to_degrees(),
                stroke_mm: s,
            }
        }
        (None, None) => unreachable!("clap requires one of --thigh-deg and --stroke-mm"),
    };
    if args.json {
        return Ok(serde_json::to_string(&out)? + "\n");
    }
    Ok(format!(
        "q_U {:.3} deg <-> stroke q_Th {:.2} mm\n",
        out.thigh_deg, out.stroke_mm
    ))
}

#[derive(Serialize)]
struct MobilityJson {
    contacts: Vec<usize>,
    m_r: usize,
    rank: usize,
    variables: usize,
}

fn mobility(g: &RoverGeometry, args: &MobilityArgs) -> Result<String> {
    let (state, contacts) = args.config.state(g)?;
    let m = g.mobility(&state, contacts);
    let out = MobilityJson {
        contacts: contacts.iter().map(|i| i + 1).collect(),
        m_r: m.m_r,
        rank: m.rank,
        variables: mammoth_kinematics::MOBILITY_VARIABLES,
    };
    if args.json {
        return Ok(serde_json::to_string(&out)? + "\n");
    }
    let lifted = LEG_COUNT - contacts.len();
    Ok(format!(
        "{}\n(rank {} of {} variables; legs {contacts} in contact, {lifted} lifted)\n",
        out.m_r, out.rank, out.variables
    ))
}
