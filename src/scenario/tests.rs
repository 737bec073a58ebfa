use super::*;

fn set(text: &str) -> Override {
    Override::parse_set(text).unwrap()
}

#[test]
fn every_builtin_parses() {
    for b in BUILTIN_SCENARIOS {
        let loaded = load(b.name, &[]).unwrap_or_else(|e| panic!("{}: {e}", b.name));
        assert_eq!(loaded.name, b.name);
        assert!(
            loaded.file.surface.and_then(|s| s.source).is_some(),
            "{} has a surface",
            b.name
        );
    }
}

#[test]
fn overrides_replace_single_keys() {
    let loaded = load(
        "crater",
        &[set("rover.m_payload=8"), set("integrator.method=rk4")],
    )
    .unwrap();
    let rover = loaded.file.rover.unwrap();
    assert_eq!(rover.m_payload, Some(8.0));
    assert_eq!(rover.m_annulus, None);
    let integrator = loaded.file.integrator.unwrap();
    assert_eq!(integrator.method.as_deref(), Some("rk4"));
    assert_eq!(integrator.rtol, Some(1e-6), "keys not overridden stay");
    assert_eq!(
        loaded.sources.origin("rover.m_payload"),
        Origin::Option("--set rover.m_payload=8".into())
    );
}

#[test]
fn surface_short_and_table_forms_merge() {
    let loaded = load("crater", &[set("surface.params.depth=2")]).unwrap();
    let surface = loaded.file.surface.unwrap();
    assert_eq!(surface.source.as_deref(), Some("crater"));
    assert_eq!(surface.params.unwrap()["depth"], 2.0);
}

#[test]
fn unknown_key_names_key_file_and_line() {
    let text = "surface = \"crater\"\n\n[rover]\nm_payload = 3\nm_paylod = 4\n";
    let err = load::parse("s.toml", text, &[]).unwrap_err();
    assert_eq!(
        err.origin,
        Origin::File {
            file: "s.toml".into(),
            line: Some(5)
        }
    );
    assert!(err.message.contains("m_paylod"), "{err}");
}

#[test]
fn wrong_type_names_the_line() {
    let text = "surface = \"crater\"\n[initial]\nomega_s = \"fast\"\n";
    let err = load::parse("s.toml", text, &[]).unwrap_err();
    assert_eq!(
        err.origin,
        Origin::File {
            file: "s.toml".into(),
            line: Some(3)
        }
    );
}

#[test]
fn unknown_override_key_names_the_option() {
    let err = load("crater", &[set("rover.m_paylod=8")]).unwrap_err();
    assert_eq!(err.origin, Origin::Option("--set rover.m_paylod=8".into()));
    assert!(err.to_string().contains("m_paylod"), "{err}");
    assert!(Override::parse_set("novalue").is_err());
}

#[test]
fn non_finite_numbers_are_rejected_with_their_key_and_line() {
    let text = "surface = \"crater\"\n[environment]\ng = nan\n";
    let err = load::parse("s.toml", text, &[]).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("environment.g"));
    assert_eq!(
        err.origin,
        Origin::File {
            file: "s.toml".into(),
            line: Some(3)
        }
    );
}

#[test]
fn missing_file_says_what_exists() {
    let err = load("no/such/scenario.toml", &[]).unwrap_err();
    assert!(err.message.contains("crater"), "{err}");
}

fn resolved(spec: &str, sets: &[&str]) -> Result<Resolved, ScenarioError> {
    let overrides: Vec<Override> = sets.iter().map(|s| set(s)).collect();
    resolve(&load(spec, &overrides)?)
}

#[test]
fn builtins_resolve_with_the_papers_values() {
    let crater = resolved("crater", &[]).unwrap();
    assert_eq!(crater.surface, "crater");
    assert_eq!(crater.duration, 60.0);
    assert_eq!((crater.initial.x, crater.initial.y), (-40.0, 40.0));
    assert_eq!(crater.initial.omega_s.y, 7.0);
    assert_eq!(crater.rover.total_mass(), 26.0);
    assert_eq!(crater.integrator.rtol, 1e-6);
    let no_annulus = resolved("wavefield-no-annulus", &[]).unwrap();
    assert_eq!(no_annulus.rover.total_mass(), 21.0);
    let incline = resolved("incline", &[]).unwrap();
    assert_eq!(incline.surface_params, vec![("slope".to_owned(), 0.2)]);
}

#[test]
fn bad_values_name_the_key_and_where_it_was_set() {
    let err = resolved("crater", &["rover.m_payload=-1"]).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("rover.m_payload"));
    assert_eq!(
        err.origin,
        Origin::Option("--set rover.m_payload=-1".into())
    );
    let err = resolved("crater", &["rover.radius=0"]).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("rover.radius"), "{err}");
    let err = resolved("crater", &["integrator.rtol=0"]).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("integrator.rtol"));
    let err = resolved("crater", &["integrator.method=euler"]).unwrap_err();
    assert!(err.message.contains("dopri5"), "{err}");
    let err = resolved("crater", &["rover.j_p=[1, 1, -1]"]).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("rover.j_p"), "{err}");
    let err = resolved("crater", &["initial.q_si=[0, 0, 0, 0]"]).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("initial.q_si"));
}

#[test]
fn bad_value_in_a_file_names_its_line() {
    let text = "surface = \"crater\"\n\n[environment]\ng = 9.81\nair_density = -0.02\n";
    let (file, sources) = load::parse("s.toml", text, &[]).unwrap();
    let loaded = Loaded {
        name: "s".into(),
        file,
        sources,
    };
    let err = resolve(&loaded).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("environment.air_density"), "{err}");
    assert_eq!(
        err.origin,
        Origin::File {
            file: "s.toml".into(),
            line: Some(5)
        }
    );
}

#[test]
fn a_scenario_without_surface_is_an_error() {
    let (file, sources) = load::parse("s.toml", "duration = 3\n", &[]).unwrap();
    let err = resolve(&Loaded {
        name: "s".into(),
        file,
        sources,
    })
    .unwrap_err();
    assert_eq!(err.key.as_deref(), Some("surface"));
}

#[test]
fn the_readmes_complete_example_is_valid_and_sets_every_section() {
    let readme = include_str!("../../README.md");
    let start = readme.find("```toml\n").expect("README has a TOML example") + "```toml\n".len();
    let text = &readme[start..start + readme[start..].find("```").unwrap()];
    let (file, sources) = load::parse("README.md", text, &[]).unwrap_or_else(|e| panic!("{e}"));
    for (section, present) in [
        ("surface", file.surface.is_some()),
        ("rover", file.rover.is_some()),
        ("environment", file.environment.is_some()),
        ("initial", file.initial.is_some()),
        ("integrator", file.integrator.is_some()),
        ("stop", file.stop.is_some()),
        ("plot", file.plot.is_some()),
    ] {
        assert!(present, "the example sets [{section}]");
    }
    let resolved = resolve(&Loaded {
        name: "example".into(),
        file,
        sources,
    })
    .unwrap();
    assert_eq!(resolved.stop.region, Some([-100.0, 100.0, -100.0, 100.0]));
    assert_eq!(resolved.rover.total_mass(), 26.0);
}

#[test]
fn vector_components_and_integer_keys_take_numbers() {
    let r = resolved(
        "crater",
        &["initial.omega_s[1]=3.5", "integrator.max_steps=100"],
    )
    .unwrap();
    assert_eq!(r.initial.omega_s.y, 3.5);
    assert_eq!(r.initial.omega_s.x, 0.0, "the other components stay");
    assert_eq!(r.integrator.max_steps, 100);
    let o = Override::number("integrator.max_steps", 1000.0, Origin::Option("x".into()));
    let r = resolve(&load("crater", &[o]).unwrap()).unwrap();
    assert_eq!(r.integrator.max_steps, 1000);
    let err = resolved("crater", &["integrator.max_steps=10.5"]).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("integrator.max_steps"), "{err}");
    let err = resolved("crater", &["initial.omega_s[3]=1"]).unwrap_err();
    assert!(err.message.contains("3 components"), "{err}");
    assert_eq!(
        err.origin,
        Origin::Option("--set initial.omega_s[3]=1".into())
    );
}

#[test]
fn derived_wind_keys_work_in_files_and_overrides() {
    let text = "surface = \"crater\"\n[environment]\nwind_speed = 6.0\nwind_direction_deg = 90.0\n";
    let (file, sources) = load::parse("s.toml", text, &[]).unwrap();
    let r = resolve(&Loaded {
        name: "s".into(),
        file,
        sources,
    })
    .unwrap();
    assert!(r.environment.wind.x.abs() < 1e-12 && (r.environment.wind.y - 6.0).abs() < 1e-12);
    // Over a file's `wind`, an override of the direction keeps the file's speed.
    let text = "surface = \"crater\"\n[environment]\nwind = [4.0, 0.0, 0.0]\n";
    let (file, sources) =
        load::parse("s.toml", text, &[set("environment.wind_direction_deg=180")]).unwrap();
    let r = resolve(&Loaded {
        name: "s".into(),
        file,
        sources,
    })
    .unwrap();
    assert!(
        (r.environment.wind.x + 4.0).abs() < 1e-12,
        "{:?}",
        r.environment.wind
    );
    let r = resolved("crater", &["environment.wind_speed=10"]).unwrap();
    assert_eq!(
        r.environment.wind.x, 10.0,
        "direction from the default wind (+x)"
    );
}

#[test]
fn derived_wind_with_wind_is_an_error_naming_both() {
    let text = "surface = \"crater\"\n[environment]\nwind = [4.0, 0.0, 0.0]\nwind_speed = 3.0\n";
    let err = load::parse("s.toml", text, &[]).unwrap_err();
    assert_eq!(
        err.origin,
        Origin::File {
            file: "s.toml".into(),
            line: Some(4)
        }
    );
    assert!(
        err.message.contains("environment.wind_speed")
            && err.message.contains("`environment.wind`"),
        "{err}"
    );
    let err = load(
        "crater",
        &[
            set("environment.wind_speed=3"),
            set("environment.wind=[1,0,0]"),
        ],
    )
    .unwrap_err();
    assert!(
        err.message.contains("environment.wind_speed")
            && err.message.contains("`environment.wind`"),
        "{err}"
    );
    let err = resolved("crater", &["environment.wind_speed=-1"]).unwrap_err();
    assert_eq!(err.key.as_deref(), Some("environment.wind_speed"));
}
