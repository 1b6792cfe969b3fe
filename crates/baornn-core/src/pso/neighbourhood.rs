//! The swarm's ranking and its neighbourhoods: the sort by personal best an iteration
//! begins with, and the rank of each particle's neighbourhood best drawn from its exact law
//! with one uniform (MATLAB draws N − 1 others without replacement; see the `pso` module).

/// The rank (0 = best) among `m` ranked items of the best of `k` (1 ≤ k ≤ m) drawn without
/// replacement, from one uniform `u` in [0, 1): the r with P(R ≥ r + 1) ≤ u < P(R ≥ r), where
/// P(R ≥ r) = C(m − r, k) / C(m, k). The reference of [`best_of_draw_rank_cached`].
#[cfg(test)]
fn best_of_draw_rank(u: f64, m: usize, k: usize) -> usize {
    let (mut r, mut tail) = (0, 1.0);
    loop {
        // Now tail = P(R ≥ r + 1); it is 0 at r = m − k, so the loop ends there at the latest.
        tail *= (m - r - k) as f64 / (m - r) as f64;
        if u >= tail {
            return r;
        }
        r += 1;
    }
}

/// Sorts the swarm by personal best: `order` becomes the stable sort of itself by
/// [`total_order_key`] of `best` (the integer `f64::total_cmp` compares), `rank` its inverse,
/// and `moved` is cleared. Without `incremental` it is an insertion sort of (key, particle)
/// pairs (the order of the last iteration is nearly right, so it is close to one pass).
/// With `incremental`, `order` and `rank` must be such a sort's result, after which only the
/// particles flagged in `moved` changed their bests: the others are still in sorted order,
/// so the moved ones are taken out, sorted among themselves and merged back, ties going to
/// the earlier place in `order`. That is the stable sort's own result (sorted by key, then by
/// the place before), without shifting the unmoved particles one place at a time past each
/// moved one. `pairs` is scratch of `order`'s length.
pub(super) fn sort_swarm(
    best: &[f64],
    order: &mut [usize],
    rank: &mut [usize],
    moved: &mut [bool],
    pairs: &mut [(i64, usize)],
    incremental: bool,
) {
    fn insertion_sort(pairs: &mut [(i64, usize)]) {
        for i in 1..pairs.len() {
            let item = pairs[i];
            let mut j = i;
            while j > 0 && pairs[j - 1].0 > item.0 {
                pairs[j] = pairs[j - 1];
                j -= 1;
            }
            pairs[j] = item;
        }
    }
    let n = order.len();
    if !incremental {
        for (pair, &i) in pairs.iter_mut().zip(order.iter()) {
            *pair = (total_order_key(best[i]), i);
        }
        insertion_sort(pairs);
        for (r, &(_, i)) in pairs.iter().enumerate() {
            order[r] = i;
            rank[i] = r;
        }
    } else {
        let kept = order.iter().filter(|&&i| !moved[i]).count();
        if kept == n {
            return;
        }
        let (mut a, mut b) = (0, kept);
        for &i in order.iter() {
            let pair = (total_order_key(best[i]), i);
            if moved[i] {
                pairs[b] = pair;
                b += 1;
            } else {
                pairs[a] = pair;
                a += 1;
            }
        }
        let (still, fresh) = pairs.split_at_mut(kept);
        insertion_sort(fresh);
        let (mut a, mut b) = (0, 0);
        for (r, slot) in order.iter_mut().enumerate() {
            // `rank` still holds the old places of the two heads (only placed ones change).
            let take_still = b == fresh.len()
                || (a < still.len() && {
                    let ((ka, ia), (kb, ib)) = (still[a], fresh[b]);
                    ka < kb || (ka == kb && rank[ia] < rank[ib])
                });
            let i = if take_still {
                a += 1;
                still[a - 1].1
            } else {
                b += 1;
                fresh[b - 1].1
            };
            *slot = i;
            rank[i] = r;
        }
    }
    moved.fill(false);
}

/// The integer whose order is [`f64::total_cmp`]'s: the transform that function applies to
/// both operands before comparing them as `i64`.
#[inline(always)]
fn total_order_key(v: f64) -> i64 {
    let bits = v.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

/// `best_of_draw_rank` (the reference, in the tests) with its tail products kept across the draws of one (m, k):
/// `tails[..*filled]` hold P(R ≥ r + 1) for r = 0, 1, …, each the same product of the same
/// factors in the same order as that function forms it (so the same bits, and the same rank
/// for every u), extended eight at a time as far as a draw needs. Start each (m, k) with
/// `*filled = 0`; `tails` needs m − k + 1 entries. Most draws then cost one block of
/// comparisons instead of a division per rank stepped over.
pub(super) fn best_of_draw_rank_cached(
    u: f64,
    m: usize,
    k: usize,
    tails: &mut [f64],
    filled: &mut usize,
) -> usize {
    // Eight entries at a time: the tails do not increase (each is the one before times a
    // factor in [0, 1], rounded), so the entries above u come first and counting them finds
    // the first r with u ≥ tails[r], with no branch per entry for the predictor to miss (R is
    // random; a step-by-step scan mispredicted its exit on nearly every draw).
    const CHUNK: usize = 8;
    // tails[m − k] = 0 ≤ u ends every draw there at the latest.
    let len = m - k + 1;
    let mut base = 0;
    loop {
        let end = (base + CHUNK).min(len);
        while *filled < end {
            let r = *filled;
            let tail = if r == 0 { 1.0 } else { tails[r - 1] };
            tails[r] = tail * ((m - r - k) as f64 / (m - r) as f64);
            *filled += 1;
        }
        let above = tails[base..end].iter().filter(|&&t| u < t).count();
        if base + above < end {
            return base + above;
        }
        base = end;
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    use super::*;

    /// The cached, block-by-block draw gives the reference's rank for every u: random
    /// uniforms and both ends of every rank's interval, over every (m, k) of swarms up to
    /// 120, the cache carried across the draws of one (m, k) as a tick carries it.
    #[test]
    fn cached_draws_equal_the_reference_draw() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut tails = [0.0; 120];
        let mut checked = 0;
        for m in 1..120 {
            for k in 1..=m {
                let mut filled = 0;
                let mut us: Vec<f64> = (0..40).map(|_| rng.random::<f64>()).collect();
                let mut tail = 1.0;
                for r in 0..=m - k {
                    let next = tail * ((m - r - k) as f64 / (m - r) as f64);
                    us.extend([next, tail, f64::from_bits(tail.to_bits() - 1)]);
                    tail = next;
                }
                us.push(0.0);
                for u in us.into_iter().filter(|u| (0.0..1.0).contains(u)) {
                    let want = best_of_draw_rank(u, m, k);
                    let got = best_of_draw_rank_cached(u, m, k, &mut tails, &mut filled);
                    assert_eq!(got, want, "m={m} k={k} u={u:e}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 500_000, "{checked}");
    }

    /// The one-draw neighbourhood best has the law of MATLAB's k draws without replacement:
    /// exactly (each rank's u-interval against the binomial formula) and empirically (against
    /// drawing the subsets by a shuffle).
    #[test]
    fn one_draw_neighbourhood_ranks_follow_the_law_of_k_draws() {
        fn choose(n: usize, k: usize) -> f64 {
            if k > n {
                return 0.0;
            }
            (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
        }
        for m in 1..40 {
            for k in 1..=m {
                let mut tail = 1.0;
                for r in 0..=m - k {
                    let next = tail * ((m - r - k) as f64 / (m - r) as f64);
                    let exact = choose(m - r - 1, k - 1) / choose(m, k);
                    assert!((tail - next - exact).abs() < 1e-12, "m={m} k={k} r={r}");
                    // Just inside each end of the interval the draw gives r.
                    assert_eq!(best_of_draw_rank(next, m, k), r);
                    if tail - next > 1e-12 {
                        assert_eq!(best_of_draw_rank(tail - 1e-13, m, k), r);
                    }
                    tail = next;
                }
            }
        }
        let (m, k, draws) = (99, 24, 200_000);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let (mut one, mut shuffled) = ([0u32; 100], [0u32; 100]);
        let mut items: [usize; 99] = core::array::from_fn(|i| i);
        for _ in 0..draws {
            one[best_of_draw_rank(rng.random::<f64>(), m, k)] += 1;
            for j in 0..k {
                let r = rng.random_range(j..m);
                items.swap(j, r);
            }
            shuffled[*items[..k].iter().min().unwrap()] += 1;
        }
        for r in 0..=m - k {
            // Within five standard deviations, plus a few counts for the rare far ranks.
            let expected = draws as f64 * choose(m - r - 1, k - 1) / choose(m, k);
            for counts in [&one, &shuffled] {
                let c = counts[r] as f64;
                assert!(
                    (c - expected).abs() <= 5.0 * expected.sqrt() + 3.0,
                    "r={r}: {c} draws, {expected} expected"
                );
            }
        }
    }

    /// The incremental sort gives the full stable sort's order and ranks, over random swarms
    /// with many ties (+∞ included) and random subsets of changed bests, up and down.
    #[test]
    fn incremental_sort_equals_the_stable_sort() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        for _ in 0..400 {
            let n = rng.random_range(1..70);
            let value = |rng: &mut Xoshiro256PlusPlus| {
                let v = rng.random_range(0..12);
                if v == 11 {
                    f64::INFINITY
                } else {
                    v as f64
                }
            };
            let mut best: Vec<f64> = (0..n).map(|_| value(&mut rng)).collect();
            let mut order: Vec<usize> = (0..n).collect();
            let mut rank = vec![0; n];
            let mut moved = vec![false; n];
            let mut pairs = vec![(0, 0); n];
            sort_swarm(&best, &mut order, &mut rank, &mut moved, &mut pairs, false);
            for round in 0..8 {
                let mut want = order.clone();
                for p in 0..n {
                    if rng.random_range(0..4) == 0 {
                        best[p] = value(&mut rng);
                        moved[p] = true;
                    }
                }
                want.sort_by(|&a, &b| best[a].total_cmp(&best[b]));
                sort_swarm(&best, &mut order, &mut rank, &mut moved, &mut pairs, true);
                assert_eq!(order, want, "n {n} round {round}");
                for (r, &i) in order.iter().enumerate() {
                    assert_eq!(rank[i], r);
                }
                assert!(moved.iter().all(|m| !m));
            }
        }
    }

    /// The sort key orders as `f64::total_cmp` does, specials included.
    #[test]
    fn total_order_key_orders_as_total_cmp() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let specials = [
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            1e-310,
            -1e-310,
        ];
        let mut values: Vec<f64> = specials.to_vec();
        for _ in 0..2000 {
            values.push(f64::from_bits(rng.random::<u64>()));
            values.push((rng.random::<f64>() - 0.5) * 1e-3);
        }
        for a in &values {
            for b in values.iter().step_by(7) {
                assert_eq!(
                    total_order_key(*a).cmp(&total_order_key(*b)),
                    a.total_cmp(b),
                    "{a:e} {b:e}"
                );
            }
        }
    }
}
