//! A step recording (`--record`'s JSON), as the viewer reads it: parse, lay out and write
//! the page. Any input may be an error; none may panic, and the embedded data never closes
//! the page's script element.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mppi_social::driver::record::EpisodeRecording;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(recording) = EpisodeRecording::from_json(text) else {
        return;
    };
    let page = mppi_social::viewer::page(&recording);
    let empty = mppi_social::viewer::page(&EpisodeRecording {
        title: String::new(),
        steps: Vec::new(),
        end: None,
        result: None,
        ..recording
    });
    assert_eq!(page.matches("</script").count(), empty.matches("</script").count());
});
