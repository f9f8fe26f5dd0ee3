//! Speed of the map readers: the MovingAI benchmark maze (128 x 128) and its
//! 1070-line scenario file, and a 1024 x 1024 ROS map (P5, 8-bit) through
//! classification into a grid. Also checks the parsed sizes, so a bench run
//! is a smoke test of the readers on real inputs.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use iaco_qdwa::io::MapLoadOptions;
use iaco_qdwa::io::movingai::{parse_map, parse_scen, write_map};
use iaco_qdwa::io::rosmap::{parse_pgm, parse_yaml, to_grid};

fn data(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    std::fs::read_to_string(p).expect("benchmark data present")
}

fn bench_formats(c: &mut Criterion) {
    let f = Path::new("bench");
    let map_text = data("maze-128-128-10.map");
    let scen_text = data("maze-128-128-10-even-1.scen");
    let grid = parse_map(&map_text, f).expect("maze parses");
    assert_eq!((grid.width(), grid.height()), (128, 128));
    assert_eq!(parse_scen(&scen_text, f).expect("scen parses").len(), 1070);

    c.bench_function("movingai/parse_map maze 128x128", |b| {
        b.iter(|| parse_map(black_box(&map_text), f))
    });
    c.bench_function("movingai/parse_scen maze 1070 lines", |b| {
        b.iter(|| parse_scen(black_box(&scen_text), f))
    });
    c.bench_function("movingai/write_map maze 128x128", |b| {
        b.iter(|| write_map(black_box(&grid)))
    });

    // A 1024 x 1024 map_saver-style image: walls, free space, unknown grey.
    let (w, h) = (1024usize, 1024usize);
    let mut pgm = format!("P5\n# bench\n{w} {h}\n255\n").into_bytes();
    pgm.extend((0..w * h).map(|i| match (i * 7919) % 13 {
        0 => 0u8,
        1 | 2 => 205,
        _ => 254,
    }));
    let yaml = "image: b.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    let meta = parse_yaml(yaml, f).expect("yaml parses");
    let opts = MapLoadOptions::default();
    c.bench_function("rosmap/parse_pgm+to_grid 1024x1024 P5", |b| {
        b.iter(|| {
            let img = parse_pgm(black_box(&pgm), f).expect("pgm parses");
            to_grid(&img, &meta, &opts).expect("grid")
        })
    });
}

criterion_group!(benches, bench_formats);
criterion_main!(benches);
