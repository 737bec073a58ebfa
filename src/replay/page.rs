//! The page: `assets/replay/replay.html` with its stylesheet, script and the run's data put
//! in place.

use super::data::{PageData, RunJson, TerrainJson};
use super::ReplayInput;

const TEMPLATE: &str = include_str!("../../assets/replay/replay.html");
const STYLE: &str = include_str!("../../assets/replay/replay.css");
const SCRIPT: &str = include_str!("../../assets/replay/replay.js");

/// The whole page as one HTML string.
pub fn page(input: &ReplayInput) -> String {
    let terrain = input.terrain;
    let data = PageData {
        title: input.title,
        generator: format!("tumbleweed {}", env!("CARGO_PKG_VERSION")),
        terrain: TerrainJson {
            extent: terrain.extent,
            nx: terrain.nx,
            ny: terrain.ny,
            z: super::data::f32_base64(terrain.z.iter().map(|&z| f64::from(z))),
        },
        runs: input.runs.iter().map(RunJson::new).collect(),
    };
    // The serializer cannot fail on these types (string keys, no maps with other keys).
    let json = serde_json::to_string(&data).expect("page data serializes");
    // Inside <script> only `</` could end the element early.
    let json = json.replace("</", "<\\/");
    TEMPLATE
        .replace("{{TITLE}}", &html_escape(input.title))
        .replace("/*{{STYLE}}*/", STYLE)
        .replace("{{DATA}}", &json)
        .replace("/*{{SCRIPT}}*/", SCRIPT)
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('{', "&#123;")
}

#[cfg(test)]
mod tests {
    use super::super::{Geometry, ReplayRun, ReplaySample};
    use super::*;

    fn run(n: usize) -> ReplayRun {
        ReplayRun {
            name: "a </script> b".into(),
            samples: (0..n)
                .map(|i| ReplaySample {
                    t: i as f64 * 0.05,
                    r_s: [i as f64 * 0.1, 0.0, 1.0],
                    q_si: [0.0, 0.0, 0.0, 1.0],
                    q_ps: [0.0, 1.0],
                    ..Default::default()
                })
                .collect(),
            geometry: Geometry {
                r: 1.0,
                l_cr: 1.0,
                w_cr: 0.025,
                l_pr: 0.9,
                w_pr: 0.025,
                h_p: 0.1,
                w_sa: 0.2,
                m_sa: 5.0,
            },
            wind: [8.3, 0.0, 0.0],
        }
    }

    #[test]
    fn page_is_one_offline_file_with_the_data_in_place() {
        let runs = [run(1201)];
        let terrain = crate::replay::sample_terrain(&runs, &|x, y| Some(0.01 * x * y), None);
        let input = ReplayInput {
            title: "t <1>",
            runs: &runs,
            terrain: &terrain,
        };
        let html = page(&input);
        assert!(!html.contains("{{"), "every placeholder filled");
        assert!(!html.contains("http://") && !html.contains("https://"));
        assert!(html.contains("t &lt;1&gt;"));
        // The run's name with `</script>` in it cannot end the data element.
        assert_eq!(html.matches("</script>").count(), 2);
        assert!(html.len() < 3 << 20, "{} bytes", html.len());
    }
}
