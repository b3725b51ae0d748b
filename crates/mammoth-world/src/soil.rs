//! The ground's soil: Bekker pressure-sinkage, Mohr-Coulomb strength, Janosi-Hanamoto shear,
//! the Wong-Reece stress distribution's coefficients and the depth of the layer over a rigid
//! base, as named presets or explicit values. Every preset value has its source in
//! `docs/soil.md`.

use crate::Rect;

/// The parameters of a deformable soil (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct SoilParameters {
    /// The preset it came from, or `custom`.
    pub name: String,
    /// Bekker's sinkage exponent n.
    pub n: f64,
    /// Bekker's cohesive modulus k_c (N/m^(n+1)).
    pub k_c: f64,
    /// Bekker's frictional modulus k_phi (N/m^(n+2)).
    pub k_phi: f64,
    /// Mohr-Coulomb cohesion c (Pa).
    pub cohesion: f64,
    /// Mohr-Coulomb internal friction angle phi (deg).
    pub friction_angle_deg: f64,
    /// Janosi-Hanamoto shear deformation modulus K (m).
    pub shear_modulus: f64,
    /// Stiffness of unloading and reloading below the soil's largest past sinkage (Pa/m).
    pub elastic_modulus: f64,
    /// Damping of the normal stress on the speed of loading (Pa s/m).
    pub damping: f64,
    /// Wong-Reece's theta_m = (c1 + c2 s) theta_1: c1.
    pub theta_m_c1: f64,
    /// Wong-Reece's theta_m = (c1 + c2 s) theta_1: c2.
    pub theta_m_c2: f64,
    /// Depth of the soil over a rigid base (m); `None` is deep soil.
    pub layer_depth: Option<f64>,
}

/// The ground under the wheels.
#[derive(Clone, Debug, PartialEq)]
pub enum Soil {
    /// Rigid ground: the solver's contact and a shear spring at the world's
    /// `terrain.friction`, with a constant rolling resistance.
    Rigid,
    /// A deformable soil.
    Deformable(SoilParameters),
}

/// The soil of a world: one everywhere, or another inside named regions (the first region that
/// contains a point wins).
#[derive(Clone, Debug, PartialEq)]
pub struct SoilMap {
    /// The soil outside every region.
    pub default: Soil,
    /// (name, area, soil) of each region with a soil of its own.
    pub regions: Vec<(String, Rect, Soil)>,
}

impl Default for SoilMap {
    fn default() -> Self {
        Self {
            default: Soil::Rigid,
            regions: Vec::new(),
        }
    }
}

impl SoilMap {
    /// The soil at (x, y).
    pub fn at(&self, x: f64, y: f64) -> &Soil {
        self.regions
            .iter()
            .find(|(_, area, _)| area.contains(x, y))
            .map_or(&self.default, |(_, _, soil)| soil)
    }

    /// Whether every soil of the map is rigid.
    pub fn all_rigid(&self) -> bool {
        matches!(self.default, Soil::Rigid)
            && self
                .regions
                .iter()
                .all(|(_, _, s)| matches!(s, Soil::Rigid))
    }
}

/// The names of the presets, for help and errors.
pub const SOIL_PRESETS: [&str; 5] = [
    "mars_lab",
    "dry_sand",
    "lunar_regolith_simulant",
    "sandy_loam",
    "rigid",
];

/// Wong and Reece's theta_m coefficients for sand, c1 = 0.43 and c2 = 0.32 (Wong and Reece,
/// J. Terramechanics 4(1), 1967).
const SAND_THETA_M: (f64, f64) = (0.43, 0.32);
/// SCM's elastic unloading stiffness and damping as Project Chrono's SCM demo soils set them
/// (Pa/m, Pa s/m).
const CHRONO_ELASTIC: (f64, f64) = (4.0e8, 3.0e4);

impl Soil {
    /// A preset by name (see [`SOIL_PRESETS`]).
    pub fn preset(name: &str) -> Option<Soil> {
        let p = |n, k_c, k_phi, cohesion, phi, shear, (c1, c2): (f64, f64), layer| {
            Soil::Deformable(SoilParameters {
                name: name.to_string(),
                n,
                k_c,
                k_phi,
                cohesion,
                friction_angle_deg: phi,
                shear_modulus: shear,
                elastic_modulus: CHRONO_ELASTIC.0,
                damping: CHRONO_ELASTIC.1,
                theta_m_c1: c1,
                theta_m_c2: c2,
                layer_depth: layer,
            })
        };
        Some(match name {
            // Dry sand's strength and moduli over a hard base 3 cm down, the depth fitted to
            // Table 5.2's six driving trials (docs/soil.md).
            "mars_lab" => p(
                1.1,
                0.99e3,
                1528.43e3,
                1.04e3,
                28.0,
                0.01,
                SAND_THETA_M,
                Some(0.03),
            ),
            "dry_sand" => p(
                1.1,
                0.99e3,
                1528.43e3,
                1.04e3,
                28.0,
                0.02,
                SAND_THETA_M,
                None,
            ),
            "lunar_regolith_simulant" => {
                p(1.0, 1.37e3, 8.14e5, 0.8e3, 37.2, 0.036, (0.4, 0.15), None)
            }
            "sandy_loam" => p(
                0.7,
                5.27e3,
                1515.04e3,
                1.72e3,
                29.0,
                0.025,
                SAND_THETA_M,
                None,
            ),
            "rigid" => Soil::Rigid,
            _ => return None,
        })
    }

    /// The parameters, if deformable.
    pub fn parameters(&self) -> Option<&SoilParameters> {
        match self {
            Soil::Rigid => None,
            Soil::Deformable(p) => Some(p),
        }
    }
}

impl SoilParameters {
    /// The first field out of range, as (field, what is wrong).
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let bad = |field: &'static str, msg: &str| Err((field, msg.to_string()));
        let finite_non_negative = |v: f64| v.is_finite() && v >= 0.0;
        if !(self.n.is_finite() && self.n > 0.0 && self.n <= 3.0) {
            return bad("n", "the sinkage exponent must be in (0, 3]");
        }
        if !finite_non_negative(self.k_c) {
            return bad("k_c", "must be a finite modulus >= 0 (N/m^(n+1))");
        }
        if !finite_non_negative(self.k_phi) {
            return bad("k_phi", "must be a finite modulus >= 0 (N/m^(n+2))");
        }
        if self.k_c + self.k_phi <= 0.0 {
            return bad("k_phi", "k_c and k_phi cannot both be 0");
        }
        if !finite_non_negative(self.cohesion) {
            return bad("cohesion", "must be a finite stress >= 0 (Pa)");
        }
        if !(self.friction_angle_deg.is_finite() && (0.0..=60.0).contains(&self.friction_angle_deg))
        {
            return bad("friction_angle_deg", "must be in 0..=60 deg");
        }
        if !(self.shear_modulus.is_finite()
            && self.shear_modulus > 0.0
            && self.shear_modulus <= 1.0)
        {
            return bad("shear_modulus", "must be in (0, 1] m");
        }
        if !(self.elastic_modulus.is_finite() && self.elastic_modulus > 0.0) {
            return bad("elastic_modulus", "must be a finite stiffness > 0 (Pa/m)");
        }
        if !finite_non_negative(self.damping) {
            return bad("damping", "must be finite and >= 0 (Pa s/m)");
        }
        if !(self.theta_m_c1.is_finite() && (0.0..=1.0).contains(&self.theta_m_c1)) {
            return bad("theta_m_c1", "must be in 0..=1");
        }
        if !(self.theta_m_c2.is_finite() && (-1.0..=1.0).contains(&self.theta_m_c2)) {
            return bad("theta_m_c2", "must be in -1..=1");
        }
        if let Some(d) = self.layer_depth
            && !(d.is_finite() && (0.0..=10.0).contains(&d))
        {
            return bad(
                "layer_depth",
                "must be in 0..=10 m (leave it out for deep soil)",
            );
        }
        Ok(())
    }

    /// The scalar fields a `[soil]` table may give explicitly, in the file's order.
    fn values_mut(&mut self) -> [&mut f64; 10] {
        [
            &mut self.n,
            &mut self.k_c,
            &mut self.k_phi,
            &mut self.cohesion,
            &mut self.friction_angle_deg,
            &mut self.shear_modulus,
            &mut self.elastic_modulus,
            &mut self.damping,
            &mut self.theta_m_c1,
            &mut self.theta_m_c2,
        ]
    }

    /// Bekker's modulus for a contact of width `b` (m): k_c / b + k_phi (N/m^(n+2)).
    pub fn bekker_modulus(&self, b: f64) -> f64 {
        self.k_c / b + self.k_phi
    }

    /// tan(phi).
    pub fn friction(&self) -> f64 {
        self.friction_angle_deg.to_radians().tan()
    }
}

/// A `[soil]` table or a `[[soil.regions]]` entry: a preset, each value of which may be given
/// explicitly instead.
#[derive(Debug, Default, serde::Deserialize)]
pub(crate) struct SoilFields {
    #[serde(default)]
    pub preset: Option<String>,
    pub n: Option<f64>,
    pub k_c: Option<f64>,
    pub k_phi: Option<f64>,
    pub cohesion: Option<f64>,
    pub friction_angle_deg: Option<f64>,
    pub shear_modulus: Option<f64>,
    pub elastic_modulus: Option<f64>,
    pub damping: Option<f64>,
    pub theta_m_c1: Option<f64>,
    pub theta_m_c2: Option<f64>,
    /// Depth of the layer over a rigid base (m); `"deep"` or left out keeps the preset's.
    pub layer_depth: Option<LayerDepth>,
}

/// A layer depth in metres, or `"deep"`.
#[derive(Debug, Clone, Copy, serde::Deserialize)]
#[serde(untagged)]
pub(crate) enum LayerDepth {
    Metres(f64),
    Named(DeepSoil),
}

#[derive(Debug, Clone, Copy, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum DeepSoil {
    Deep,
}

/// The `[soil]` table. (serde cannot deny unknown fields next to a flattened struct, so the
/// keys no field took are collected in `unknown` and rejected by the check.)
#[derive(Debug, serde::Deserialize)]
pub(crate) struct SoilFile {
    #[serde(default)]
    pub regions: Vec<toml::Spanned<SoilRegionFile>>,
    #[serde(flatten)]
    pub fields: SoilFields,
    #[serde(flatten)]
    pub unknown: std::collections::BTreeMap<String, toml::Value>,
}

/// A `[[soil.regions]]` entry.
#[derive(Debug, serde::Deserialize)]
pub(crate) struct SoilRegionFile {
    pub name: String,
    pub min: [f64; 2],
    pub max: [f64; 2],
    #[serde(flatten)]
    pub fields: SoilFields,
    #[serde(flatten)]
    pub unknown: std::collections::BTreeMap<String, toml::Value>,
}

impl SoilFields {
    /// The soil these fields make, or (field, what is wrong).
    pub(crate) fn soil(&self) -> Result<Soil, (String, String)> {
        let preset = self.preset.as_deref().unwrap_or("mars_lab");
        let Some(base) = Soil::preset(preset) else {
            return Err((
                "preset".into(),
                format!(
                    "unknown soil preset \"{preset}\" (one of {})",
                    SOIL_PRESETS.join(", ")
                ),
            ));
        };
        // The explicit values, in the order of `SoilParameters::values_mut`.
        let values = [
            self.n,
            self.k_c,
            self.k_phi,
            self.cohesion,
            self.friction_angle_deg,
            self.shear_modulus,
            self.elastic_modulus,
            self.damping,
            self.theta_m_c1,
            self.theta_m_c2,
        ];
        let explicit = values.iter().any(Option::is_some) || self.layer_depth.is_some();
        let Soil::Deformable(mut p) = base else {
            if explicit {
                return Err((
                    "preset".into(),
                    "the rigid soil takes no parameters (its friction is terrain.friction)".into(),
                ));
            }
            return Ok(Soil::Rigid);
        };
        for (value, slot) in values.into_iter().zip(p.values_mut()) {
            if let Some(v) = value {
                *slot = v;
            }
        }
        match self.layer_depth {
            Some(LayerDepth::Metres(d)) => p.layer_depth = Some(d),
            Some(LayerDepth::Named(DeepSoil::Deep)) => p.layer_depth = None,
            None => {}
        }
        if explicit {
            p.name = format!("{preset} (modified)");
        }
        p.check().map_err(|(f, m)| (f.to_string(), m))?;
        Ok(Soil::Deformable(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_is_valid_and_named() {
        for name in SOIL_PRESETS {
            let soil = Soil::preset(name).expect("a preset");
            if let Some(p) = soil.parameters() {
                assert_eq!(p.check(), Ok(()), "{name}");
                assert_eq!(p.name, name);
            } else {
                assert_eq!(name, "rigid");
            }
        }
        assert_eq!(Soil::preset("mud"), None);
    }

    #[test]
    fn bad_values_name_their_field() {
        let Some(Soil::Deformable(good)) = Soil::preset("dry_sand") else {
            panic!()
        };
        type Spoil = fn(&mut SoilParameters);
        let cases: [(Spoil, &str); 6] = [
            (|p| p.n = 0.0, "n"),
            (|p| p.friction_angle_deg = 61.0, "friction_angle_deg"),
            (|p| p.k_phi = -1.0, "k_phi"),
            (|p| p.layer_depth = Some(-0.01), "layer_depth"),
            (|p| p.cohesion = f64::NAN, "cohesion"),
            (|p| p.shear_modulus = 0.0, "shear_modulus"),
        ];
        for (spoil, field) in cases {
            let mut p = good.clone();
            spoil(&mut p);
            assert_eq!(p.check().map_err(|(f, _)| f), Err(field));
        }
    }
}
