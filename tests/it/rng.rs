//! The one seeded stream (solvers::rng): SplitMix64 against its reference
//! outputs, and the moments and ranges of its derived draws.

use raygait::solvers::rng::SplitMix64;

#[test]
fn splitmix64_matches_its_reference_stream() {
    // Reference outputs of SplitMix64 from state 0 (Vigna's splitmix64.c):
    // 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4.
    let mut r = SplitMix64(0);
    assert_eq!(
        r.uniform(),
        (0xe220a8397b1dcdaf_u64 >> 11) as f64 / (1u64 << 53) as f64
    );
    assert_eq!(
        r.uniform(),
        (0x6e789e6aa1b965f4_u64 >> 11) as f64 / (1u64 << 53) as f64
    );
    let mut r = SplitMix64(42);
    let n = 20000;
    let v: Vec<f64> = (0..n).map(|_| r.normal()).collect();
    let mean = v.iter().sum::<f64>() / n as f64;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    assert!(
        mean.abs() < 0.03 && (var - 1.0).abs() < 0.04,
        "{mean} {var}"
    );
}

#[test]
fn splitmix64_bits_match_the_reference_and_below_stays_in_range() {
    // Vigna's splitmix64.c from state 0: the first two raw outputs.
    let mut r = SplitMix64(0);
    assert_eq!(r.next_u64(), 0xe220a8397b1dcdaf);
    assert_eq!(r.next_u64(), 0x6e789e6aa1b965f4);
    let mut r = SplitMix64(9);
    let mut counts = [0usize; 7];
    for _ in 0..70_000 {
        counts[r.below(7)] += 1;
    }
    // Each bin expects 10 000 (binomial SD about 93): 6 SD either side.
    for c in counts {
        assert!((9_440..=10_560).contains(&c), "{counts:?}");
    }
    let mut r = SplitMix64(5);
    for _ in 0..10_000 {
        let x = r.range(-2.0, 3.0);
        assert!((-2.0..3.0).contains(&x), "{x}");
    }
}

/// Window length and largest lag of the shifted-copy search.
const WINDOW: usize = 8;
const LAG: usize = 1000;

/// The pairs (a, b, lag) among `starts` such that stream b's first
/// `WINDOW` outputs are stream a's outputs `lag` steps in (0 <= lag <=
/// `LAG`; lag 0 counts only for a != b). Each stream's first window is
/// hashed by its first output and confirmed on all `WINDOW`, so the search
/// costs one hash probe per output rather than a comparison per pair.
fn shifted_copies(starts: &[SplitMix64]) -> Vec<(usize, usize, usize)> {
    let heads: Vec<Vec<u64>> = starts
        .iter()
        .map(|s| {
            let mut r = s.clone();
            (0..WINDOW).map(|_| r.next_u64()).collect()
        })
        .collect();
    let mut by_first: std::collections::HashMap<u64, Vec<usize>> = Default::default();
    for (b, h) in heads.iter().enumerate() {
        by_first.entry(h[0]).or_default().push(b);
    }
    let mut found = Vec::new();
    for (a, s) in starts.iter().enumerate() {
        let mut r = s.clone();
        let run: Vec<u64> = (0..LAG + WINDOW).map(|_| r.next_u64()).collect();
        for lag in 0..=LAG {
            let Some(bs) = by_first.get(&run[lag]) else {
                continue;
            };
            for &b in bs {
                if (lag > 0 || a != b) && heads[b][..] == run[lag..lag + WINDOW] {
                    found.push((a, b, lag));
                }
            }
        }
    }
    found
}

#[test]
fn keyed_streams_of_small_seeds_share_no_shifted_run() {
    let streams: Vec<SplitMix64> = (0..4)
        .flat_map(|seed| (0..10_000).map(move |key| SplitMix64::keyed(seed, key)))
        .collect();
    let found = shifted_copies(&streams);
    assert!(
        found.is_empty(),
        "{} shifted copies, e.g. {:?}",
        found.len(),
        &found[..found.len().min(5)]
    );
    // The search finds what it looks for: the old start, seed ^ (key + 1)
    // x increment, made about half of seed 1's streams shifted copies of
    // another within lag 20 (issue 27).
    let old: Vec<SplitMix64> = (0..100u64)
        .map(|key| SplitMix64(1 ^ key.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15)))
        .collect();
    let copies = shifted_copies(&old);
    assert!(copies.len() >= 40, "{copies:?}");
    assert!(copies.iter().all(|&(_, _, lag)| lag <= 100), "{copies:?}");
}

#[test]
fn keyed_streams_differ_per_key_and_per_seed_and_repeat_for_the_same_pair() {
    let first = |seed, key| SplitMix64::keyed(seed, key).next_u64();
    assert_eq!(first(1, 7), first(1, 7));
    let mut heads: Vec<u64> = (0..4)
        .flat_map(|seed| (0..1000).map(move |key| first(seed, key)))
        .collect();
    heads.sort_unstable();
    heads.dedup();
    assert_eq!(heads.len(), 4000);
    // Keyed draws are uniform: 40 000 first uniforms in 10 bins, each
    // expecting 4000 (binomial SD 60), within 6 SD.
    let mut bins = [0usize; 10];
    for seed in 0..4 {
        for key in 0..10_000 {
            bins[(SplitMix64::keyed(seed, key).uniform() * 10.0) as usize] += 1;
        }
    }
    assert!(bins.iter().all(|c| (3640..=4360).contains(c)), "{bins:?}");
}
