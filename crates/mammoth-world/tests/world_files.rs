//! The shipped world files load, their collision shapes agree with the height function, and bad
//! files are refused with the file, line and field named.

use mammoth_world::parry::math::Vector;
use mammoth_world::parry::query::Ray;
use mammoth_world::{ShapeRole, World};

fn worlds_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../worlds")
}

fn mars_lab() -> World {
    World::load(worlds_dir().join("mars_lab.toml")).unwrap()
}

/// The height of the world's collision shapes at (x, y), by a ray cast down from 5 m.
fn cast_height(world: &World, x: f64, y: f64) -> f64 {
    let ray = Ray::new(Vector::new(x, y, 5.0), Vector::new(0.0, 0.0, -1.0));
    world
        .collision_shapes(0.0)
        .iter()
        .filter_map(|s| s.shape.cast_ray(&s.pose, &ray, 10.0, true))
        .fold(f64::INFINITY, f64::min)
        .mul_add(-1.0, 5.0)
}

#[test]
fn every_shipped_world_loads() {
    for entry in std::fs::read_dir(worlds_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            World::load(&path).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

#[test]
fn mars_lab_is_17_by_7_with_highway_mounds_and_crater() {
    let w = mars_lab();
    assert_eq!(w.size, [17.0, 7.0]);
    for region in ["highway", "mounds", "crater"] {
        assert!(w.region(region).is_some(), "{region}");
    }
    let highway = w.region("highway").unwrap().area;
    for x in [0.5, 4.5, 8.0, 16.5] {
        assert_eq!(
            w.height_at(x, highway.center()[1]),
            0.0,
            "the highway is flat"
        );
    }
    assert!(w.height_at(5.8, 1.5) > 0.2, "the tallest mound");
    assert!(w.height_at(13.0, 1.5) < -0.2, "the crater floor");
    assert!(w.walls.is_some());
    assert!(!w.obstacles.is_empty());
}

#[test]
fn collision_shapes_follow_the_height_function() {
    let w = mars_lab();
    let roles: Vec<ShapeRole> = w.collision_shapes(0.0).iter().map(|s| s.role).collect();
    assert!(roles.contains(&ShapeRole::Floor) && roles.contains(&ShapeRole::Terrain));
    assert_eq!(roles.iter().filter(|r| **r == ShapeRole::Wall).count(), 4);
    // On the mounds, in the crater, on the highway and at a patch border (away from obstacles),
    // off the 5 cm grid: parry's height-field ray cast misses a ray exactly through a vertex.
    let points = [
        (5.8037, 1.5029),
        (2.7011, 0.9023),
        (13.0042, 1.5013),
        (12.3031, 2.1007),
    ];
    for (x, y) in points
        .into_iter()
        .chain([(4.5013, 4.0021), (9.4986, 1.0033)])
    {
        let want = w.height_at(x, y);
        let got = cast_height(&w, x, y);
        // The height field interpolates 5 cm cells linearly.
        assert!(
            (got - want).abs() < 5e-3,
            "({x}, {y}): cast {got:.4}, model {want:.4}"
        );
    }
}

#[test]
fn obstacles_are_inflated_on_request() {
    let w = mars_lab();
    let (x, y) = (6.0, 6.0); // the 0.15 m block
    assert!((cast_height(&w, x, y) - 0.15).abs() < 1e-9);
    let ray = Ray::new(Vector::new(x, y, 5.0), Vector::new(0.0, 0.0, -1.0));
    let inflated = w.collision_shapes(0.1);
    let block = inflated.iter().find(|s| s.name == "block 0.15 m").unwrap();
    let toi = block.shape.cast_ray(&block.pose, &ray, 10.0, true).unwrap();
    assert!((5.0 - toi - 0.25).abs() < 1e-9);
}

fn refused(text: &str) -> String {
    World::from_toml(text, "worlds/bad.toml")
        .unwrap_err()
        .to_string()
}

const GOOD_HEAD: &str =
    "name = \"t\"\nsize = [4.0, 3.0]\n[terrain]\nresolution = 0.05\nfriction = 0.8\n";

#[test]
fn unknown_fields_wrong_types_and_bad_values_name_file_line_and_field() {
    let unknown = refused(&format!("{GOOD_HEAD}colour = \"red\"\n"));
    assert!(unknown.starts_with("worlds/bad.toml:6:"), "{unknown}");
    assert!(unknown.contains("colour"), "{unknown}");

    let wrong_type =
        refused("name = \"t\"\nsize = \"big\"\n[terrain]\nresolution = 0.05\nfriction = 0.8\n");
    assert!(wrong_type.starts_with("worlds/bad.toml:2:"), "{wrong_type}");

    let missing = refused("name = \"t\"\nsize = [4.0, 3.0]\n");
    assert!(missing.contains("terrain"), "{missing}");

    let bad_box = refused(&format!(
        "{GOOD_HEAD}\n[[obstacles]]\nshape = \"box\"\nname = \"b\"\ncenter = [1.0, 1.0, 0.0]\nsize = [1.0, -1.0, 1.0]\n"
    ));
    assert!(bad_box.starts_with("worlds/bad.toml:7:"), "{bad_box}");
    assert!(bad_box.contains("field `obstacles[0].size`"), "{bad_box}");

    let bad_shape = refused(&format!(
        "{GOOD_HEAD}\n[[obstacles]]\nshape = \"cone\"\nname = \"b\"\ncenter = [1.0, 1.0, 0.0]\n"
    ));
    assert!(bad_shape.contains("cone"), "{bad_shape}");

    let outside = refused(&format!(
        "{GOOD_HEAD}\n[[obstacles]]\nshape = \"sphere\"\nname = \"far\"\ncenter = [9.0, 1.0, 0.0]\nradius = 0.1\n"
    ));
    assert!(
        outside.contains("obstacles[0].center") && outside.contains("outside"),
        "{outside}"
    );

    let overlap = refused(&format!(
        "{GOOD_HEAD}\n[[terrain.patches]]\nname = \"a\"\nmin = [0.0, 0.0]\nmax = [2.0, 2.0]\n[[terrain.patches]]\nname = \"b\"\nmin = [1.0, 1.0]\nmax = [3.0, 3.0]\n"
    ));
    assert!(
        overlap.contains("terrain.patches[1]") && overlap.contains("overlaps"),
        "{overlap}"
    );

    let missing_file = World::load("worlds/does_not_exist.toml")
        .unwrap_err()
        .to_string();
    assert!(
        missing_file.starts_with("worlds/does_not_exist.toml: cannot read"),
        "{missing_file}"
    );
}

const PLANNING: &str = "\n[planning]\nstart = { x = 1.0, y = 1.5, z = 0.6 }\ngoal = { x = 3.0, y = 1.5, z = 0.6, yaw_deg = 90.0 }\nz_range = [0.25, 0.78]\nr_singe = 2.0\nr_tunnel_kj = 0.1\n";

#[test]
fn a_planning_section_is_read_in_si_units_and_checked_field_by_field() {
    let w = World::from_toml(&format!("{GOOD_HEAD}{PLANNING}"), "worlds/p.toml").unwrap();
    let p = w.planning.unwrap();
    assert_eq!(p.start.position, [1.0, 1.5, 0.6]);
    assert!((p.goal.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // Defaults: beta 10 deg, l = 0.2, 10 cm inflation, SO(2) yaw, the hips' +-135 deg.
    assert!((p.beta_min.to_degrees() - 10.0).abs() < 1e-12);
    assert_eq!((p.ell, p.obstacle_margin), (0.2, 0.1));
    assert!((p.yaw_range[1] - p.yaw_range[0] - std::f64::consts::TAU).abs() < 1e-12);
    assert!((p.hip_range[1].to_degrees() - 135.0).abs() < 1e-12);

    let bad_ell = refused(&format!("{GOOD_HEAD}{PLANNING}ell = 1.5\n"));
    assert!(bad_ell.starts_with("worlds/bad.toml:7:"), "{bad_ell}");
    assert!(bad_ell.contains("field `planning.ell`"), "{bad_ell}");
    let outside = refused(&format!(
        "{GOOD_HEAD}{}",
        PLANNING.replace("x = 3.0", "x = 9.0")
    ));
    assert!(
        outside.contains("planning.goal") && outside.contains("outside"),
        "{outside}"
    );
    let low = refused(&format!(
        "{GOOD_HEAD}{}",
        PLANNING.replace("z = 0.6 }", "z = 0.1 }")
    ));
    assert!(low.contains("planning.start.z"), "{low}");
    // Sampling bounds: the world's extent unless narrowed, and the endpoints inside them.
    assert_eq!(p.x_range, [0.0, 4.0]);
    let narrowed = World::from_toml(
        &format!("{GOOD_HEAD}{PLANNING}x_range = [0.5, 3.5]\ny_range = [1.0, 2.0]\n"),
        "worlds/p.toml",
    )
    .unwrap()
    .planning
    .unwrap();
    assert_eq!(
        (narrowed.x_range, narrowed.y_range),
        ([0.5, 3.5], [1.0, 2.0])
    );
    let beyond = refused(&format!("{GOOD_HEAD}{PLANNING}y_range = [0.0, 9.0]\n"));
    assert!(beyond.contains("planning.y_range"), "{beyond}");
    let start_out = refused(&format!("{GOOD_HEAD}{PLANNING}x_range = [2.0, 3.5]\n"));
    assert!(
        start_out.contains("planning.start") && start_out.contains("sampled region"),
        "{start_out}"
    );
    let unknown = refused(&format!("{GOOD_HEAD}{PLANNING}speed = 3\n"));
    assert!(unknown.contains("speed"), "{unknown}");
}

const FLAT: &str =
    "name = \"f\"\nsize = [6.0, 4.0]\n[terrain]\nresolution = 0.05\nfriction = 0.8\n";

#[test]
fn soils_are_presets_with_explicit_values_and_regions() {
    use mammoth_world::Soil;
    // No [soil]: rigid, today's model.
    let w = World::from_toml(FLAT, "f.toml").unwrap();
    assert!(w.soil.all_rigid());
    let w = mars_lab();
    let Soil::Deformable(lab) = w.soil.at(5.0, 4.0) else {
        panic!("the Mars Lab's highway is sand")
    };
    assert_eq!(lab.name, "mars_lab");
    assert_eq!(lab.layer_depth, Some(0.03));
    let text = format!(
        "{FLAT}[soil]\npreset = \"dry_sand\"\nshear_modulus = 0.015\n\
         [[soil.regions]]\nname = \"pad\"\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\npreset = \"rigid\"\n\
         [[soil.regions]]\nname = \"thin\"\nmin = [2.0, 0.0]\nmax = [3.0, 4.0]\npreset = \"lunar_regolith_simulant\"\nlayer_depth = 0.02\n"
    );
    let w = World::from_toml(&text, "s.toml").unwrap();
    let Soil::Deformable(sand) = w.soil.at(4.0, 2.0) else {
        panic!()
    };
    assert_eq!(sand.name, "dry_sand (modified)");
    assert_eq!((sand.shear_modulus, sand.layer_depth), (0.015, None));
    assert_eq!(w.soil.at(0.5, 0.5), &Soil::Rigid);
    let Soil::Deformable(thin) = w.soil.at(2.5, 2.0) else {
        panic!()
    };
    assert_eq!((thin.n, thin.layer_depth), (1.0, Some(0.02)));
    // "deep" takes a preset's layer away.
    let w = World::from_toml(
        &format!("{FLAT}[soil]\npreset = \"mars_lab\"\nlayer_depth = \"deep\"\n"),
        "d.toml",
    )
    .unwrap();
    assert_eq!(w.soil.at(1.0, 1.0).parameters().unwrap().layer_depth, None);
}

#[test]
fn bad_soils_name_the_file_and_field() {
    for (soil, field) in [
        ("n = 0.0", "soil.n"),
        ("n = -1.0", "soil.n"),
        ("friction_angle_deg = 61.0", "soil.friction_angle_deg"),
        ("k_c = -5.0", "soil.k_c"),
        ("layer_depth = -0.1", "soil.layer_depth"),
        ("cohesion = nan", "soil.cohesion"),
        ("preset = \"mud\"", "soil.preset"),
        ("mu = 0.5", "soil.mu"),
        ("preset = \"rigid\"\nn = 1.0", "soil.preset"),
    ] {
        let text = format!("{FLAT}[soil]\n{soil}\n");
        let e = World::from_toml(&text, "bad.toml").unwrap_err().to_string();
        assert!(
            e.starts_with("bad.toml:") && e.contains(field),
            "{soil}: {e}"
        );
    }
    let text = format!(
        "{FLAT}[soil]\npreset = \"mars_lab\"\n[[soil.regions]]\nname = \"r\"\nmin = [1.0, 1.0]\n\
         max = [0.0, 2.0]\n"
    );
    let e = World::from_toml(&text, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("soil.regions[0]"), "{e}");
}

/// `World::surface_at` (terrain or an obstacle's top, whichever is higher) is the height the
/// world's collision shapes give a ray cast down, over the block, the rocks and the mounds of
/// the sec. 5.3 world.
#[test]
fn the_true_surface_is_what_a_ray_cast_down_meets() {
    let world = World::load(worlds_dir().join("block_on_rocks.toml")).unwrap();
    let mut worst: f64 = 0.0;
    let mut on_obstacles = 0;
    for i in 0..180 {
        for j in 0..60 {
            // Off the 5 cm grid, so no sample lies exactly on an edge.
            let (x, y) = (0.0123 + 0.05 * i as f64, 0.0171 + 0.05 * j as f64);
            let surface = world.surface_at(x, y);
            if surface > world.height_at(x, y) + 1e-9 {
                on_obstacles += 1;
            }
            worst = worst.max((surface - cast_height(&world, x, y)).abs());
        }
    }
    assert!(on_obstacles > 100, "{on_obstacles} samples on obstacles");
    assert!(worst < 1e-6, "worst {worst} m");
}
