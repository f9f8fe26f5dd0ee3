//! The map file formats: MovingAI `.map` / `.scen` and ROS map_server YAML + PGM.

use std::path::{Path, PathBuf};

use iaco_qdwa::grid::{Cell, Grid};
use iaco_qdwa::io::movingai::{check_scen, parse_map, read_map, read_scen, write_map};
use iaco_qdwa::io::{MapLoadOptions, load_map};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// The benchmark maps with their sizes and scenario files.
const BENCH: [(&str, usize, usize, &str); 3] = [
    ("arena.map", 49, 49, "arena.map.scen"),
    (
        "random-32-32-20.map",
        32,
        32,
        "random-32-32-20-random-1.scen",
    ),
    (
        "maze-128-128-10.map",
        128,
        128,
        "maze-128-128-10-even-1.scen",
    ),
];

#[test]
fn benchmark_maps_load_with_their_sizes() {
    for (map, w, h, _) in BENCH {
        let g = read_map(&data(map)).unwrap();
        assert_eq!((g.width(), g.height()), (w, h), "{map}");
        assert!(g.count_blocked() > 0 && g.count_blocked() < w * h, "{map}");
        let via_dispatch = load_map(&data(map), &MapLoadOptions::default()).unwrap();
        assert_eq!(via_dispatch, g);
    }
    // Spot checks against the text: arena's corner is a tree, (3, 1) is free.
    let g = read_map(&data("arena.map")).unwrap();
    assert!(g.is_blocked(Cell::new(0, 0)));
    assert!(g.is_free(Cell::new(3, 1)));
    assert!(g.is_blocked(Cell::new(15, 1)));
}

#[test]
fn every_scen_line_reads_back_in_range() {
    // Data lines per file (the maze file has no `version` line).
    let counts = [130, 409, 1070];
    for ((map, w, h, scen), count) in BENCH.into_iter().zip(counts) {
        let g = read_map(&data(map)).unwrap();
        let entries = read_scen(&data(scen)).unwrap();
        assert_eq!(entries.len(), count, "{scen}");
        check_scen(&entries, &g, &data(scen)).unwrap();
        for e in &entries {
            assert_eq!(e.map, map);
            assert_eq!((e.width, e.height), (w, h));
            assert!(
                g.contains(e.start) && g.contains(e.goal),
                "{scen}:{}",
                e.line
            );
            assert!(g.is_free(e.start) && g.is_free(e.goal), "{scen}:{}", e.line);
            assert!(
                e.optimal >= e.start.octile(e.goal) - 1e-6,
                "{scen}:{}",
                e.line
            );
        }
    }
}

#[test]
fn scen_fields_are_exact() {
    let e = read_scen(&data("arena.map.scen")).unwrap();
    assert_eq!(e[0].line, 2);
    assert_eq!(e[0].bucket, 0);
    assert_eq!(e[0].start, Cell::new(19, 26));
    assert_eq!(e[0].goal, Cell::new(19, 29));
    assert_eq!(e[0].optimal, 3.0);
    assert_eq!(e[1].optimal, 2.41421356);
    // CRLF file: the optimal length parses without the '\r'.
    let r = read_scen(&data("random-32-32-20-random-1.scen")).unwrap();
    assert_eq!(r[0].start, Cell::new(5, 16));
    assert_eq!(r[0].goal, Cell::new(31, 24));
    assert_eq!(r[0].optimal, 31.31370850);
    assert_eq!(r[0].bucket, 7);
    let m = read_scen(&data("maze-128-128-10-even-1.scen")).unwrap();
    assert_eq!(m[0].line, 1);
    assert_eq!(m[0].optimal, 268.85281372);
}

#[test]
fn write_then_parse_round_trips() {
    for (map, _, _, _) in BENCH {
        let g = read_map(&data(map)).unwrap();
        let text = write_map(&g);
        assert!(text.starts_with(&format!(
            "type octile\nheight {}\nwidth {}\nmap\n",
            g.height(),
            g.width()
        )));
        assert_eq!(parse_map(&text, Path::new("x.map")).unwrap(), g);
    }
    let g = Grid::from_rows(&["..@", "@..", "..."]).unwrap();
    assert_eq!(
        write_map(&g),
        "type octile\nheight 3\nwidth 3\nmap\n..@\n@..\n...\n"
    );
}
