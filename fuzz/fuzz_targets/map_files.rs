//! A `map_server` map: the input's text up to its first NUL byte is the YAML file, the bytes
//! after it the PGM image. Parse both and build the grid. Any input may be an error; none may
//! panic, exhaust memory (aliases refused, nesting bounded) or overflow the stack; a grid
//! built has its stated size and every cell in [0, 1].
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use mppi_costs::map::MapYaml;

fuzz_target!(|data: &[u8]| {
    let (yaml, image) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let image = mppi_costs::map::parse_pgm(image, "fuzz.pgm");
    if let Ok(image) = &image {
        assert_eq!(image.pixels.len(), image.width * image.height);
        assert!(image.pixels.iter().all(|&p| p <= image.maxval));
    }
    let Ok(text) = std::str::from_utf8(yaml) else { return };
    let Ok(map) = MapYaml::parse(text, Path::new("fuzz/map.yaml")) else {
        return;
    };
    assert!(map.resolution.is_finite() && map.resolution > 0.0, "{map:?}");
    assert!(map.origin.iter().all(|v| v.is_finite()), "{map:?}");
    if let Ok(image) = image
        && let Ok(grid) = map.grid(&image, 1.0)
    {
        assert_eq!((grid.width(), grid.height()), (image.width, image.height));
        assert!(grid.cells().iter().all(|c| (0.0..=1.0).contains(c)));
    }
});
