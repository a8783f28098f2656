// Throwaway probe (not committed): EXR -> AgX display values -> optional triangular dither -> PNG.
use raytracer::color::{Display, ViewTransform};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (input, output, amp) = (&a[1], &a[2], a[3].parse::<f32>().unwrap());
    let img = exr::prelude::read_first_rgba_layer_from_file(
        input,
        |res, _| (res.width(), vec![[0f32; 3]; res.width() * res.height()]),
        |(w, px): &mut (usize, Vec<[f32; 3]>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = [r, g, b]
        },
    )
    .unwrap();
    let (w, px) = img.layer_data.channel_data.pixels;
    let h = px.len() / w;
    let d = Display::new(ViewTransform::AgX);
    let mut out = image::RgbImage::new(w as u32, h as u32);
    let mut state = 0x12345678u64;
    for (i, p) in px.iter().enumerate() {
        let v = d.apply(glam::Vec3::from(*p));
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = ((state >> 40) as f32) / (1u64 << 24) as f32;
        let o = 2.0 * u - 1.0;
        let tri = o.signum() * (1.0 - (1.0 - o.abs()).sqrt()); // triangular on [-1,1]
        let n = tri * amp;
        let q = |c: f32| ((c + n).clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
        out.put_pixel((i % w) as u32, (i / w) as u32, image::Rgb([q(v.x), q(v.y), q(v.z)]));
    }
    out.save(output).unwrap();
}
