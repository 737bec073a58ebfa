//! No scenario text and no `--set` may panic the loader: arbitrary text, and soups of the
//! scenario language's own pieces (keys, sections, values), as `codegen/tests/parse_no_panic.rs`
//! does for the terrain parser. Every failure is a `ScenarioError` that renders.

use proptest::prelude::*;
use tumbleweed::scenario::{Override, Template};

fn piece() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "surface",
        "name",
        "duration",
        "[rover]",
        "[environment]",
        "[initial]",
        "[integrator]",
        "[stop]",
        "[plot]",
        "[surface]",
        "[surface.params]",
        "m_payload",
        "radius",
        "j_s",
        "c_p",
        "wind",
        "wind_speed",
        "wind_direction_deg",
        "contact_xy",
        "q_si",
        "omega_s",
        "theta",
        "method",
        "rtol",
        "atol",
        "step",
        "sample",
        "max_steps",
        "region",
        "extent",
        "source",
        "=",
        "\n",
        " ",
        ".",
        ",",
        "[",
        "]",
        "[[",
        "]]",
        "{",
        "}",
        "\"",
        "\"crater\"",
        "\"rk4\"",
        "1",
        "0",
        "-1",
        "1e308",
        "1e-300",
        "nan",
        "inf",
        "-0.0",
        "100.0",
        "1.5",
        "true",
        "[1, 2, 3]",
        "[1, 2, 3, 4, 5]",
        "[[1,0,0],[0,1,0],[0,0,1]]",
        "#",
        "'",
        "\\u0000",
        "é",
    ])
}

fn soup() -> impl Strategy<Value = String> {
    prop::collection::vec(piece(), 0..40).prop_map(|p| p.join(""))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn arbitrary_scenario_text_does_not_panic(text in ".{0,200}") {
        if let Err(e) = Template::parse("fuzz.toml", &text) {
            let _ = e.to_string();
        }
    }

    #[test]
    fn scenario_soup_does_not_panic(text in soup()) {
        match Template::parse("fuzz.toml", &text) {
            Ok(template) => { let _ = template.apply(&[]); }
            Err(e) => { let _ = e.to_string(); }
        }
    }

    /// `--set` text, arbitrary and made of the pieces, applied to a valid scenario.
    #[test]
    fn set_parsing_does_not_panic(key in soup(), value in soup(), raw in ".{0,80}") {
        let template = Template::parse("fuzz.toml", "surface = \"crater\"\n").unwrap();
        for text in [format!("{key}={value}"), raw.clone()] {
            match Override::parse_set(&text) {
                Ok(o) => match template.apply(&[o]) {
                    Ok(_) => {}
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                },
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}
