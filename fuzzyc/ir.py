"""The fixed-point intermediate form: integers only, the contract of both backends.

`lower` builds it from a model; `backends.c` and `backends.python` only print
it, and `verify` proves that what they print agrees bit for bit.  Every number
here is an integer and every format is named once, below.

Formats
    raw         int16: a variable's value in steps (value = raw * step_num / step_den)
    degree      Q15 in int32: 0 .. 32768 is membership 0 .. 1
    position    chain inputs: k + degree of term k+1, in Q(frac_bits), uint16
    coordinate  Q14: a point of an output universe, 0 .. 16384 is lo .. hi
    area        Q29 in int32: a coordinate length (Q14) times a degree (Q15)
    ratio       Q16: the defuzzified point, 0 .. 65536 is lo .. hi

Arithmetic (the templates follow it step by step; ASR is a right shift that
floors for negative numbers too, written portably in C):

  clamp       raw = min(max(raw, raw_lo), raw_hi);  g = raw - raw_lo
  fuzzify     (chain input: a strong partition whose terms are ordered)
              seg = cells[g >> shift];  if seg + 1 < segments and g >= starts[seg + 1]: seg += 1
              position = bases[seg] + (((g - starts[seg]) * slopes[seg] + 2^15) >> 16)  (rounded: exact at the peaks)
              k = position >> frac_bits;  d = (position & (2^frac_bits - 1)) << (15 - frac_bits)
              term k has degree ONE - d and term k + 1 degree d; all others 0
              (table input: any partition, e.g. a B-spline of order 3)
              i = g >> shift;  f = g & (2^shift - 1);  for j < width: term t = first[i] + j,
              v0 = degrees[i][j] - BIAS, v1 = degrees[i + 1][t - first[i + 1]] - BIAS (0 outside
              that row), degree of t = clamp(v0 + ASR((v1 - v0) * f, shift), 0, ONE); others 0
              (direct input: triangles, trapezoids and rectangles overlapping in any way)
              x = g << shift;  per term with corners a <= b <= c <= d (scaled the same):
              degree = ONE if b <= x <= c;  0 if x <= a or x >= d;  ((x - a) << 15) / (b - a)
              if x < b;  else ((d - x) << 15) / (d - c)  (x < 2^16: no overflow)
              (wide, Controller.wide_degrees: under AND = min or product where the rules leave some
              combination of one term per input uncovered, the rules beside it conclude
              different terms (or, with log tables, every term of an input is thin somewhere)
              and some rule fires as thin as 16 Q15 steps, see lower_wide._needs_wide_degrees; no
              hedged or combined terms, no condition programs)
              every degree is Q30
              (0 .. 2^30) instead, ONE << 15 its 1 and 'is not' (ONE << 15) - degree:
              chain: k = bases[seg] >> frac_bits, e = edge_widths[seg]; d = 0 if e = 0, else
              n = ((g << edge_shift) - edge_starts[seg]) << 15, q = n / e, d = (q << 15) +
              ((((n - q e) << 15) + (e >> 1)) / e): the rounded 2^30 (x - a) / e on the upper
              term's rising edge (its corners scaled as the direct input's; lower checks 0 <=
              x - a <= e < 2^16, so n < 2^31, and d within a Q15 step of the exact degree at
              every raw offset); term k has degree 2^30 - d (0 at the top of the universe) and
              term k + 1 degree d if d > 0;  direct: 2^30 on [b, c], else with n = (x - a) << 15,
              e = b - a (rising) or n = (d - x) << 15, e = d - c (falling), q = n / e: degree =
              (q << 15) + ((((n - q e) << 15) + (e >> 1)) / e) (the remainder < 2^16: no
              overflow; 2^30 (x - a) / (b - a) rounded, never a tie: e < 2^16);
              table: the Q15 degree << 15, or from a log table (Table.log: where wide degrees
              are chosen and every degree table of the base has one, see lower_log.log_table) the
              values l = -log2(degree) in Q10 (uint16, at most LOG_ZERO, 2^-64; no bias),
              interpolated as the Q15 ones but rounded, LOG_ZERO outside the next row:
              l = v0 + ASR((v1 - v0) * f + ((1 << shift) >> 1), shift) (|v1 - v0| <= LOG_ZERO
              and shift <= 15: within int32; l lies between v0 and v1, so 0 <= l <= LOG_ZERO),
              then raised, degree = wide_from_log(l): n = l >> 10, 0 if n > 30, else
              e = (l >> 4) & 63, v = EXP2_Q30[e] - (((EXP2_Q30[e] - EXP2_Q30[e + 1]) * (l & 15)
              + 8) >> 4) (2^30 2^(-(l & 1023) / 2^10) to 2^-16 of itself; the difference
              < 2^24, times 15 < 2^31), (v + ((1 << n) >> 1)) >> n; lower checks at every raw
              offset that l is within 1.5 units of the exact -log2 degree down to 2^-56 (and
              above 55 << 10 beyond), and the degree within 2^-10 of the exact one plus a unit
              (2^-30) down to 2^-28 (below, within 1 + 2^-8 units)
              (scaled, Controller.log_scaled: AND = min or product, every input with terms on a log table,
              every output normalised, no OR-ed rows or hedged conclusions, under min no 'is not'
              without its own table; lower_wide._log_scaled)
              each term's interpolated l first (LOG_ZERO for the terms off its row); then
              scale = the min over the rules of the max over their literals (not DONT_CARE) of
              l, at most LOG_ZERO: the strongest rule's -log2 strength before its weight; then
              each term's degree = 0 if l = LOG_ZERO, else wide_from_log(l - scale if l > scale,
              else 0): the degrees times 2^(scale / 2^10), clamped at 1, whose min is every
              rule's strength times the same power of two (the min of values scaled alike and
              clamped is their min scaled and clamped, and no rule's exceeds 1); the outputs,
              all normalised, do not change.  AND = product (every output points or
              integrated by the discrete rule): scale = the min over the rules without a
              literal at LOG_ZERO of the sum of their literals' l (else N_IN LOG_ZERO; the
              sums < 2^31, lower checks (2 N_IN + 1) LOG_ZERO < 2^31); a term is active (its rules
              candidates) if l < LOG_ZERO, and a candidate's wide strength (before its
              weight) is 2^30 if S = sum of its literals' l - scale is 0, else
              wide_from_log(min(S, LOG_ZERO)) (S >= 0): the product of the true degrees
              times one power of two for every rule, whichever inputs it tests.  A literal
              'is not T' (log_not: where it has no table of its own, see not, below; beside
              complete covers only, see lower_wide._log_tables) takes l' = log_from_wide(2^30 - wide_from_log(l)) for T's l, in the scale and
              in S (a candidate with some l' = LOG_ZERO fires 0): log_from_wide(v) =
              LOG_ZERO if v <= 0, else v shifted left n times to 2^29 <= x <= 2^30,
              k = (x - 2^29) >> 23 (0 .. 64), r = ((x - 2^29) & (2^23 - 1)) >> 13,
              LOG2_Q10[k] - (((LOG2_Q10[k] - LOG2_Q10[k + 1]) * r + 512) >> 10) (no
              correction at k = 64) plus n << 10, at most LOG_ZERO (-log2 of v / 2^30 to
              a unit; the differences < 2^5, times r < 2^10)
              (not, Input.nots: wide degrees with log tables where some rule tests a curved
              term with 'is not'; lower_wide._not_tables) each negated term of a log-tabled
              input has its own table of n = -log2(1 - degree) in Q10 on the raw grid itself
              (no interpolation: the peaks lie on raw points, where n is LOG_ZERO), read at g
              (the raw value clamped to the input's range, less raw_lo); 'is not T' then reads
              n instead of T's degree: unscaled, its wide degree is wide_from_log(n) (0 for
              LOG_ZERO), not 2^30 - degree; scaled under AND = min, n counts as that literal's
              l in the scale and its degree is 0 if n = LOG_ZERO, else wide_from_log(n - scale
              if n > scale, else 0); scaled under a product, l' = n (no log_not).  Every
              negated literal of such a base is on a log-tabled input, and the tables hold at
              most NOT_ENTRIES (8192) values (else none: 2^30 - degree and log_not, or, beside
              an uncovered combination, Q15 tables); lower checks nothing more (the values are
              the exact ones rounded: the complement to 3.4e-4 of itself)
              (hedged: a condition `x is very far` tests a term of its own, after the
              fuzzified ones) degree = (hedged(d << 15) + 2^14) >> 15, d the base term's
              degree and hedged the hedges' arithmetic of a conclusion (see hedges; never
              fires); its rules are in the base term's mask (a hedge keeps the support),
              its own mask row is empty
              (combined, under AND = min: a conjunction testing one input more than once,
              `x is not A and x is not B`, tests a term of its own, after the hedged ones)
              degree = the min over its literals (term or hedged term, negated: ONE - degree);
              its rules are in the mask of its first un-negated literal's fuzzified term, or
              idle if every literal is negated; its own mask row is empty
  candidates  rules whose every literal can be non-zero: the AND over inputs of the
              OR of idle[input] (the rules that do not need a term of it: don't care or
              'is not'; what passes where no term of a partition that does not cover its
              universe is active) and masks[input][term] over the input's non-zero terms
  strength    per candidate, wide (Q30) and Q15.  AND = min: strength = the min of its literal
              degrees (negated: ONE - degree), then (strength * weight + 2^14) >> 15, and
              wide = strength << 15.  AND = min on wide degrees (fuzzify, wide): wide = the
              min of the literals' wide degrees (2^30 for none), OR-ed as under WIDE_ANDS
              below, then wide = wide_product(wide, weight) and strength = (wide + 2^14) >> 15,
              as under a product: the outputs take the wide level formats (see levels).
              AND = product on wide degrees: wide = 2^30, then per literal wide degree d
              wide = wide_product30(wide, d) = wh dh + ((wh dl + wl dh + ((wl dl) >> 15)
              + 2^14) >> 15), wh = wide >> 15, wl = wide & 0x7FFF, dh = d >> 15, dl = d & 0x7FFF
              (each partial product < 2^30, the sum < 2^31; within a unit of wide d / 2^30,
              exact when either is 2^30), then the weight and strength as above.  AND = product: wide = 2^30, then for each literal degree d
              and the weight, left to right, wide = (wide * d + 2^14) >> 15 (in int32 as
              (wide >> 15) * d + (((wide & 0x7FFF) * d + 2^14) >> 15)), and
              strength = (wide + 2^14) >> 15.  The wide strength keeps a product of small
              degrees exact to 2^-30 where Q15 would round it to a few steps.
              The other t-norms fold the same way, s = ONE (Q15 ANDS) or w = 2^30 (WIDE_ANDS),
              then s = T(s, d) per literal degree d (a, b > 0; T(a, 0) = T(0, b) = 0):
                bounded_difference  max(0, a + b - ONE)                      (exact)
                drastic_product     b if a = ONE, a if b = ONE, else 0       (exact)
                nilpotent_minimum   min(a, b) if a + b > ONE, else 0         (exact)
                hamacher_product    n = a b, e = a + b - ((n + 2^14) >> 15) (>= max(a, b)),
                                    (n + (e >> 1)) / e                 (within a step)
                einstein_product    (wide) n = wide_product(w, d), e = ONE + ((wide_product(2^30 - w,
                                    ONE - d) + 2^14) >> 15) (2^15 .. 2^16 - 1), q = n / e,
                                    w = (q << 15) + ((((n - q e) << 15) + (e >> 1)) / e):
                                    w d / (1 + (1 - w)(1 - d)) to 2^-16 of itself
              with the weight and the wide/Q15 strengths as under min (Q15 ANDS) or product
              (WIDE_ANDS).  A rule whose condition is an OR of conjunctions that cannot be
              split into one rule per conjunction (an OR other than max, or an output that
              does not aggregate by max) is one row per conjunction, in the condition's
              order: every row but the last has or_next set and concludes nothing, and its
              wide strength w (before the weight) is OR-ed into A (0 before a rule's first
              row) and the row ends; the last row's own w becomes OR(A, w), then A = 0,
              and the weight and what follows apply to it (Q15 ANDS: strength = (w + 2^14)
              >> 15).  OR (or_op) on wide strengths, S(0, b) = b, S(a, 0) = a, else:
                max                 max(a, b)                                (exact)
                bounded_sum, normalized_sum  min(2^30, a + b)                (exact)
                drastic_sum         2^30                                     (exact)
                nilpotent_maximum   2^30 if a + b >= 2^30 - 2^17, else max(a, b): 1 where the
                                    degrees sum to 1 within four Q15 steps (their rounding puts
                                    a sum of exactly 1 a step either side)
                probabilistic_sum   min(2^30, a + wide_product(b, ((2^30 - a) + 2^14) >> 15))
                einstein_sum        (uint32) n = a + b, e = ONE + ((wide_product(a, (b + 2^14)
                                    >> 15) + 2^14) >> 15), q = n / e, min(2^30, (q << 15) +
                                    ((((n - q e) << 15) + (e >> 1)) / e))
                hamacher_sum        m = wide_product(a, (b + 2^14) >> 15);  m <= 2^29: n =
                                    max(0, (a - m) + (b - m)), e = ONE - ((m + 2^14) >> 15),
                                    the quotient n / e as above;  else the dual 1 - H(p, r)
                                    of p = 2^30 - a, r = 2^30 - b (2^30 if p or r is 0):
                                    n = wide_product(p, (r + 2^14) >> 15), e = p + r - n, k the
                                    smallest shift with e >> k < 2^16, n' = n >> k, e' = e >> k,
                                    q = (n' << 15) / e', H = (q << 15) + ((((n' << 15) - q e')
                                    << 15) + (e' >> 1)) / e'
              each within a Q15 step of the exact value (the products round one operand to
              Q15); a rule's rows are candidates together: the last row's mask bits are the
              union of its rows' bits, and a row that is no candidate has w = 0.  The exact ones give the same integers in any order; the literals
              of hamacher and einstein fold in the order the condition names them (rule
              order, as the reference engine folds), the others in input order.
              (condition) A rule whose condition does not flatten into rows (an OR inside an
              AND under an OR other than max, a NOT of a compound condition under an OR
              that is not the AND's dual, one input tested twice under an AND other than
              min) is one row with every literal DONT_CARE and its condition's tree as a
              postfix program (rule.condition, uint16 codes), run on a stack of wide (Q30)
              values, at most condition_depth deep:
                literal  (input << 8) | term (NEGATED | term: 'is not'): push d << 15, d the
                         term's degree (negated: ONE - d)
                NOT      v = 2^30 - v
                AND      pop b, pop a, push (Q15 ANDS) T((a + 2^14) >> 15, (b + 2^14) >> 15) << 15,
                         T the fold's min or and_q15; (product) wide_product(a, (b + 2^14) >> 15);
                         (einstein_product) the Einstein fold of a and (b + 2^14) >> 15
                OR       pop b, pop a, push OR(a, b), the OR of alternatives (or_op) above
              in the condition's order (a and b and c: a b AND c AND, the reference engine's
              left fold); the one value left is the rule's w (Q15 ANDS: strength = (w + 2^14)
              >> 15), and the weight and what follows apply to it.  A conjunction of literals
              gives the integers of the row fold.  Such a rule is in every input's idle mask
              (its literals are DONT_CARE): a NOT can make it fire where none of its terms is
              active, so it is a candidate everywhere.
  hedges      a conclusion's hedges (`then y is very T`: rule.hedges[output], innermost first)
              turn the rule's wide strength w (after its weight) into the one that rule gives
              that output, each in int32 (a Q15 AND hedges w = strength << 15), and its Q15
              strength is then (w + 2^14) >> 15:
                very       sq(w) = a^2 + ((2ab + ((b b) >> 15) + 2^14) >> 15) with w = a 2^15 + b:
                           w^2 / 2^30 rounded, exactly
                extremely  2 sq(w) if w <= 2^29, else 2^30 - 2 sq(2^30 - w)
                somewhat   root(w, 15)
                seldom     root(2w, 14) if w <= 2^29, else 2^30 - root(2 (2^30 - w), 14)
                any        2^30
                fires      (lowering adds it last for an output with Q15 levels) max(h, 2^14) if
                           w > 0: it rounds to one Q15 step, so the rule fires there as in the
                           reference engine however thin its hedged strength
              root(y, e) = sqrt(y) 2^e (0 for y = 0): k the least with y 4^k >= 2^28, r the
              square root of y 4^k rounded to the nearest integer (bit by bit, no division),
              root = r << (e - k); so the root keeps 15 bits however thin y is
  levels      wide levels, each output folding its own way (level_fold, its aggregation):
              level[output][term] = the max of the wide strengths of the rules concluding
              it, or under level_fold = sum the sum of wide >> sum_shift, sum_shift the bit
              length of the most rules concluding one term of any summing output (one shift
              for them all; each sum stays within 2^30, 0 under max).  An output that reads
              no levels (a set folded rule by rule) folds as those that read them when they
              agree, else by max.  Then per output back to Q15 by a
              right shift r with rounding, h = (level + 2^(r-1)) >> r (r < 0: level << -r):
              r = 15 - sum_shift, or, for a normalised output (one whose value does not
              change when all its levels are scaled alike: points, and product implication
              under max aggregation), r = 15 - j with j the largest shift that keeps its top
              level << j <= 2^30, so that its largest level is near ONE however thin the
              firing.  A level that rounds to 0 does not fire.  A sampled output with min
              implication under max aggregation keeps the wide levels (levels = "wide"): its
              samples are min(h, mu << 15), in Q30, and the adaptive shift s of the sampled
              arithmetic below scales them back, so that thin clipped sets keep their ratios.
              A centre of sums (centroid of summed clipped sets) under a wide AND keeps
              them wide too (levels = "wide"): it reads no levels, but lifts each rule's
              wide strength (see centroid); so do the sets folded rule by rule that are
              lifted (see sampled, lifted) and the summed maxima of product-scaled sets
              (see maxima, summed), and, not lifted, those of a probabilistic sum under
              product implication or under min implication on wide strengths (a wide AND,
              hedged conclusions or wide degrees; see maxima, probabilistic).
  centroid    for every term with level h > 0:
                  area   += (G0 - ((G1 * h) >> 15)) * h
                  moment += (P0 + ASR((P1 + ASR(P2 * h, 15)) * h, 15)) * h
              then for every overlap row (`lower_centroid`: a piece of the minimum of
              two or more terms), with u = min(levels of its members, cap) - start,
              if u > 0, add sign times its area and moment the same way at u: the max
              of clipped sets is the alternating sum of the minima of the subsets that
              overlap (inclusion-exclusion).  Area and moment are summed modulo 2^32
              (the partial sums may leave int32, the totals do not).  A normalised
              clipped output (min implication, max aggregation, product AND) has levels
              h = H 2^lift, H the true level and lift = 15 - r from levels (0 for the
              others): each power of h beyond the first is shifted back by lift
              (G1 h >> 15 >> lift, P2 h >> 15 >> lift, ... >> 15 >> lift), the rows take
              min(levels, cap << lift) - (start << lift) (a row with start << lift > ONE
              is skipped), so that area and moment are 2^lift times the true ones and
              their ratio does not change.  Under sum aggregation (sample_aggregation =
              "sum", min or bounded_difference implication: the centre of sums) there are
              no overlap rows and no levels: each firing rule adds ASR(its term's area at h,
              rule_shift) and ASR(moment, rule_shift), h its Q15 strength, rule_shift the
              bit length of the number of rules concluding the output (the sums stay within
              2^30).  A bounded difference max(0, h + T - 1) is the trapezoid on [b, c] of
              height h whose feet are h (b - a) and h (d - c) wide: its polynomial is that
              piece's (area (c - b) h + ((b - a) + (d - c)) h^2 / 2); it always keeps its
              levels wide (lifted, below, under any AND), and with it in the controller
              every lifted centre of sums takes each further power after its multiply:
              area = G0 h - ASR(F(G1 h, h), lift), moment = P0 h + ASR(F(I h, h), lift),
              I = P1 + ASR(ASR(P2 h, 15), lift), F(t, h) = floor(t h / 2^15) as
              ASR(t, 15) h + ASR((t - ASR(t, 15) 2^15) h, 15) (so that a triangle's area,
              h^2 alone, keeps its bits at a thin h).
              Under a wide AND (levels = "wide") h is the rule's wide strength w lifted
              instead: the output keeps a lift L (30 before its first rule); a rule
              with w > 0 first lowers L to the largest L' <= L with w <= 2^30 >> L'
              (and shifts the sums so far right by L - L'), then h = w << (L - 15)
              (L >= 15) or (w + 2^(14-L)) >> (15 - L), and its area and moment are
              taken at h with lift L as above: the sums are 2^L times the true ones,
              L fitted to the strongest rule so far, so thin firing keeps 15 bits.
              The coefficients of an output's terms and rows are those of its area and
              moment in 2^-(14 + scale) of a coordinate: scale = min(8, floor(-log2 W)),
              W the sum of its terms' widths d - a as coordinates (0 for W >= 1/2), so
              that narrow terms keep their bits; the aggregated area is at most W, so the
              totals stay within a full-width term's bounds.  Moment is clamped to 0 .. area.
  points      Y[term] is the term's position: a constant (singleton), or for a linear term
              Y = clamp(ASR(A + B_1 g_1 + ... + B_n g_n + 2^13, LINEAR_SHIFT), 0, 2^14) (weighted
              sum: clamp to raw_lo .. raw_hi), g_j the offset of input j's clamped raw value,
              the sum taken in that order (`lower` bounds every partial sum in int32)
  singletons  (normalised) for every term with level h > 0 (centre of sums: first
              h = (h * W[term] + 2^14) >> 15, W the term's area relative to the largest, and
              Y[term] its centroid): area = sum of h;  moment = sum of (h * Y[term]) >> weight_shift
  weighted sum  (singletons, no normalisation: the strengths of a partition of unity sum to one)
              no level > 0: out = default_raw;  else acc = sum of (level >> p) * R[term], R the
              term's raw value (its Y), p = weight_shift;  out = clamp(ASR(acc + 2^(14 - p), 15 - p))
  sampled     (any area output) a[k], k < N: the aggregated set at the midpoint k + 1/2 of N
              equal cells of the universe (the maxima: at the k-th of N points p[k], Q14,
              ascending, sample_positions: the midpoints and the reference's grid points at
              the terms' corners, `lower_sampled.points`), from each term's degrees mu[t][k] (Q15, tabulated):
              implied v = min(h, mu) (wide levels: min(h, mu << 15)) or (mu * h + 2^14) >> 15
              (log samples, Output.sample_logs: a set clipped by min on wide levels under max,
              centroid or bisector, of a controller with scaled degrees, see fuzzify, scaled;
              lower_wide._log_samples: mu[t][k] is -log2 of the degree in Q10, below LOG_ZERO, and
              v = min(h, m), m = 2^30 if mu <= scale, else wide_from_log(min(mu - scale,
              LOG_ZERO)): the degree times 2^(scale / 2^10), 1 at most, so that v is the true
              implied sample times the strengths' power of two);  max aggregation: per term,
              h its level, a[k] = max(a[k], v); otherwise per firing rule, h its strength,
              a[k] += v (sum), min(ONE, a[k] + v) (bounded_sum, normalized_sum), a[k] + v - ((a[k] v
              + 2^14) >> 15) (probabilistic_sum);  the other t-norms as implication T(mu, h) and
              s-norms as aggregation S(a[k], v), in Q15 (p = (x y + 2^14) >> 15 of the operands x, y):
                bounded_difference, drastic_product, nilpotent_minimum, hamacher_product as under strength
                einstein_product    x, y > 0: e = 2 ONE - (x + y - p), (x y + (e >> 1)) / e
                drastic_sum         x if y = 0, y if x = 0, else ONE
                einstein_sum        e = ONE + p, (((x + y) << 15) + (e >> 1)) / e (uint32)
                hamacher_sum        ONE - hamacher_product(ONE - x, ONE - y) (ONE if either is 0)
                nilpotent_maximum   ONE if x + y >= ONE - 4 (as the OR), else max(x, y)
              (lifted) a set folded rule by rule under sum, bounded_sum, normalized_sum or
              probabilistic_sum with product implication, or min implication on wide
              strengths (a wide AND or hedged conclusions), keeps levels = "wide": its
              samples are the true set times 2^L, L (set_lift) starting at Lmax = 30
              (product) or 15 (min); a rule with w > 0 (its wide strength for the output)
              first lowers L to the largest L' <= L with w <= 2^30 >> L' and, if L' < L,
              rounds every sample of the output down to it, a = (a >> D) + ((a >> (D - 1))
              & 1), D = L - L'; then h = w << (L - 15) (L >= 15) or (w + 2^(14-L)) >> (15 - L)
              (so h <= ONE, and h > ONE / 2 for the strongest rule so far unless L = Lmax),
              cap = ONE << min(L, 15), and per sample v = min(h, mu << L) (min; L <= 15) or
              (mu h + 2^14) >> 15, folded as a[k] += v (sum), min(cap, a[k] + v) (bounded),
              min(cap, a[k] + v - (((a[k] >> L) v + 2^14) >> 15)) (probabilistic: lambda
              S(a / lambda, v / lambda) for lambda = 2^L ONE; a[k] >> L <= 2^15).  At L = 0
              this is the Q15 fold above, integer for integer; a thinner strongest rule keeps
              14 bits of its own set where Q15 kept a few steps or none.  Each sample's
              error, in 2^-L Q15 steps: 1/2 per implied sample (product; min: exact but for
              h's rounding), 3/2 per probabilistic product, 1/2 per lowering of L.  Bounds:
              v <= h <= ONE, a[k] <= cap <= 2^30 (bounded, probabilistic: for L > 15 the cap,
              2^30 < lambda, is not reached below 2^15 rules) and a[k] <= the rules' count
              times ONE < 2^31 (sum, as in Q15); mu << L <= 2^30 (min).  Either way,
              then b[k] = a[k] >> s, s the smallest shift with (max of a) >> s
              <= sample_limit = floor(2^30 / 2N^2) (no sum below can overflow), and
                centroid   moment = sum (2k + 1) b[k], area = 2N sum b[k]; on MATLAB's grid
                           (sample_grid = "ends": a[k] at lo + k (hi - lo) / (N - 1), evalfis's
                           points) moment = sum k b[k], area = (N - 1) sum b[k]
                bisector   k the first with 2 (b[0] + .. + b[k]) >= T, T = sum b[k], c = b[0] + .. + b[k-1]:
                           moment = 2k b[k] + T - 2c, area = 2N b[k]
                maxima     H = max a[k] (0: no area), K the k with a[k] = H, w[k] = p[k + 1] - p[k - 1]
                           twice the cell of point k (p[-1] = -p[0], p[N] = 2^15 - p[N - 1]: the first
                           and last cells end at the universe's ends; w[k] > 0, the sum of all w[k] is
                           2^15): mean: moment = sum over K of w[k] p[k] (<= 2^29), area = 2^14 sum
                           over K of w[k] (<= 2^29); smallest / largest: moment = p[min K] (p[max K]),
                           area = 2^14;  then divide with ratio_shift 16 (on N midpoints alone, p[k] =
                           (2k + 1) 2^13 / N and w[k] = 2^15 / N: the mean of (k + 1/2) / N over K)
              (below one) a centroid of bounded differences under bounded_sum or
              normalized_sum (below_one, trapezoid terms) also sums its rules as the
              centre of sums of bounded differences does (centroid: polys, rule_shift,
              lifted), and the wide strengths w of its firing rules, saturating: t = ONE
              2^15 + 1 if w > ONE 2^15 - t, else t + w;  where t <= ONE 2^15 (the rules'
              strengths sum to at most 1, so min(1, sum of the sets) is their sum, each
              at most its strength) area and moment are those sums' (moment clamped to
              0 .. area), else the samples'.  Thin rules imply slivers b - h (b - a) ..
              c + h (d - c) narrower than a cell, which the midpoints miss; the sum is
              exact there
  maxima      (max aggregation, any t-norm implication, trapezoids; mean, smallest or
              largest of maxima, exact) each term's height is its level h (min, product), or
              for the other t-norms E = T(peak, h) in Q15 as under sampled, peak the term's
              highest degree at the reference's midpoints (ONE if one of them has degree 1,
              else at most ONE - 1; E = 0: the term has no top); H = the largest height (0:
              the default); each term at height H has its top on [l, r]: [b, c] (product,
              bounded_difference, drastic_product, hamacher_product, einstein_product, or
              H = ONE), [b, b] where E < h (the grid misses the apex or plateau, which the
              reference then sees at its best midpoint), else (min, nilpotent_minimum) with
              u = H (min) or max(H, ONE - H) (nilpotent_minimum: mu + h > 1 and mu >= h)
              l = (a << 15) + ((u (b - a)) >> lift), r = (d << 15) - ((u (d - c)) >> lift), in
              Q29 (the others' ends are Q14 << 15), so that a plateau a few Q14 steps long
              keeps its length (lift: see centroid; 0 but for min);  a Q29 end e is the
              point (e + 2^14) >> 15;  smallest: the least l; largest: the greatest r; mean:
              over the union of the [l, r] sorted by l, with n_i the length of piece i (Q29),
              m_i = (l_i + r_i + 2^14) >> 15 twice its midpoint (Q14, <= 2^15), L the sum of
              n_i and k the least shift with L >> k < 2^15: w_i = n_i >> k, W = sum w_i,
              M = sum w_i m_i (< 2^30), (M + W) / 2W; or, if L = 0, (S + n/2) / n over its n
              distinct points with sum S;  the point p (Q14) gives out = raw_lo + ((p *
              (raw_hi - raw_lo) + 2^13) >> 14)
              Summed (sample_aggregation = "sum", min or product implication): the set is
              the sum over the firing rules of min(s, mu_t(x)) (or (mu_t(x) s + 2^14) >> 15),
              s a rule's Q15 strength and mu_t(x) = ((x - a) << 15) / (b - a) on a rising
              edge (ONE on [b, c], (d - x) << 15 / (d - c) falling, 0 outside).  Under
              product implication (levels = "wide": its maxima do not move when all the
              strengths are scaled alike) s is the rule's wide strength w > 0 lifted alike
              instead: L the largest <= 30 with max w <= 2^30 >> L, s = w << (L - 15) (L >= 15)
              or (w + 2^(14-L)) >> (15 - L), and the rule's value at x is s mu_t(x) rounded
              once: s on [b, c], ((x - a) s + ((b - a) >> 1)) / (b - a) rising, ((d - x) s
              + ((d - c - 1) >> 1)) / (d - c) falling ((x - a) s < 2^29), so that a falling
              and a rising edge over the same span that sum to a plateau keep it (the two
              offsets sum to the width less one: the quotients sum to s exactly); its kinks
              are the terms' corners and (min) each rule's a + ((s (b - a) + 2^15 - 1) >> 15),
              d - ((s (d - c) + 2^15 - 1) >> 15) (rounded into its plateau), sorted without repeats; V = the highest value
              at a kink (0 or no rule: the default); smallest / largest: the first / last
              kink at V; mean: over the segments between two neighbouring kinks both at V,
              (M + L) / 2L as above, else the rounded mean of the kinks at V.
              Bounded (sample_aggregation = "bounded_sum" or "normalized_sum", both
              min(ONE, sum) folded rule by rule), V >= ONE: the top is where the sum v_i at
              the kinks x_i is at least ONE: per segment [x_i, x_i+1] with v_i or v_i+1 >= ONE,
              [l, r] = the segment, its left end replaced by the crossing if v_i < ONE, or
              its right end if v_i+1 < ONE; crossing = x0 + ((u (x1 - x0) + (d >> 1)) / d),
              d = |v1 - v0|, u = ONE - v0 (rising) or v0 - ONE (falling), both shifted right
              together while d >= 2^16.  The pieces with r > l: smallest = the first l,
              largest = the last r, mean (M + L) / 2L; none: the first / last / rounded mean
              of the kinks with v >= ONE (V < ONE: as the sum above)
              Probabilistic (sample_aggregation = "probabilistic_sum"): the value at a kink is
              2^30 - P, P the product of the rules' ONE - v (v as the sum's term above) in
              Q30 from P = 2^30, each factor c applied as ((P >> 15) c) + (((P & 0x7FFF) c)
              >> 15) (at most P, so within 2^30); between kinks the product of linear
              factors is log-concave, so least at a kink: V and the kinks at V as the sum's,
              a segment being at V only if its midpoint (x_i + x_i+1) >> 1 is at V too.
              Under product implication, and under min implication on wide strengths (levels
              = "wide", not lifted: 1 - prod(1 - v) is no sum, its maxima move when the
              strengths are scaled alike) the rules' wide strengths w (Q30, 0 < w <= 2^30;
              s << 15 under a Q15 AND) are kept instead, and v is in Q30: min(mu << 15, w)
              (min), or (mu w + 2^14) >> 15 (product), in int32 as mu (w >> 15) + ((mu
              (w & 0x7FFF) + 2^14) >> 15), so that a rule a step or two above 0 keeps its
              slope (Q15 rounds mu s to a flat 0, 1, 2) and thin rules their ratios; each
              factor c = 2^30 - v applies as P = (P c) >> 30, in int32 by 15-bit halves:
              ph ch + ((ph cl + pl ch + ((pl cl) >> 15)) >> 15), ph = P >> 15, pl = P & 0x7FFF,
              ch = c >> 15, cl = c & 0x7FFF (each partial product < 2^30, the sum < 2^31; the
              same floor), the value 2^30 - P; a min-implied rule's kinks are the sum's at
              s = (w + 2^15 - 1) >> 15, the least degree with mu << 15 >= w (min implication
              on w = s << 15 would be the Q15 arithmetic above to the bit: it keeps that)
              Bisector (defuzzify = "bisector", max, sum, bounded_sum or normalized_sum
              aggregation, min or product implication; `lower_bisector`): each firing term
              (max: its level h, the true one times 2^lift) or rule (the sums) implies a
              trapezoid a <= l <= r <= d of height H: max: H = h, (min) l = a + ((((h (b - a))
              >> lift) + 2^14) >> 15), r = d - ((((h (d - c)) >> lift) + 2^14) >> 15) (as the
              maxima's), (product) l = b, r = c;  the sums: from the rules' wide strengths w
              (Q30), k the least with (max w) >> k <= ONE, H = w >> k, (min) l, r as under max
              at h = (w + 2^14) >> 15, lift 0 (product: b, c), the cap C = the sum of H (sum),
              or min(that, (ONE << 15) >> k) (bounded_sum, normalized_sum: min(1, sum) folded
              rule by rule; the true 1 in the heights' scale 2^-k Q30), and the sum shift S
              the least with C >> S <= ONE (max: none).
              Kinks: every trapezoid's a, l, r, d, sorted without repeats; on each interval
              [x0, x1] of width W between neighbouring kinks each trapezoid with a < x1 and
              x0 < d is linear from u to v: rising (x1 <= l) u = (H (x0 - a) + ((l - a) >> 1))
              / (l - a), v likewise at x1; flat (x1 <= r) H, H; falling (H (d - x) + ((d - r)
              >> 1)) / (d - r); the set there is (sum) one line (sum u) >> S to (sum v) >> S
              (capped: U = sum u, V = sum v both <= C, as always under sum: that line; both
              >= C: C >> S to C >> S; else, the sum crossing C at the offset (the crossing
              rounded to a Q14 step, the set C there) t = (E W + (D >> 1)) / D, D = |V - U|,
              E = C - U (rising) or U - C (falling), both shifted right together while D >=
              2^16, two pieces, min(U, C) >> S to C >> S over [0, t] and C >> S to min(V, C)
              >> S over [t, W], the point of the first or second as below);
              or (max) their upper envelope: from the line highest at x0 (ties: the higher at
              x1), each next line the one ending higher (v_j > v) that overtakes it first, at
              t = (W (u - u_j) + (D >> 1)) / D, D = (v_j - v) + (u - u_j) (t = the current
              position if u_j >= u, never before it; ties: the higher v_j), the value there
              u + ((v - u) t + (W >> 1)) / W (v < u: u - ((u - v) t + (W >> 1)) / W); its
              pieces (t0, y0) .. (t1, y1) have twice their area (t1 - t0)(y0 + y1) (within
              2^30: values <= ONE, widths summing to <= 2^14), summed to T (0: the default).
              The first piece (in order) with A > 0 and A >= (R + 1) >> 1, R = T - twice the
              area before it, holds the bisector: with N = (R + 1) >> 1, over its width w
              P(s) = 2 y0 s +- (q s + ((g - q w) s) / w), g = |y1 - y0| s, q = g / w (+ if
              y1 >= y0): twice its area left of s, to 1; bisection for the least s with P(s)
              >= N between lo = ceil(N / 2 max(y)) - 1 and hi = min(w, ceil(N / 2 min(y)))
              (w if min(y) = 0), taking lo where N - P(lo) < P(hi) - N; the point p = x0 +
              t0 + s (Q14), then out as above.  It is the nearest Q14 step to the bisector
              of the integer set (the corners and clip points within half a Q14 step, the
              values at the kinks within a Q15 step of the exact set's)
  divide      area == 0: out = default_raw.  Else s = the smallest shift with
              (area >> s) < 2^15;  q = min(((moment >> s) << ratio_shift) / (area >> s), 65536)
              out = raw_lo + ((q * (raw_hi - raw_lo) + 2^15) >> 16)

  surface     (the other strategy) per input: n = g * (points - 1); cell = n / span;
              frac = ((n - cell * span) << 12) / span, with cell = points - 2, frac = 4096
              at the top; the 2^inputs corner weights are products of frac or
              4096 - frac, each product (w * f) >> 12; out = ASR(sum of w * value + 2^11, 12)
"""

from __future__ import annotations

import math

from dataclasses import dataclass

ONE = 1 << 15  # degree 1.0
TABLE_BIAS = 1 << 14  # added to stored table degrees (uint16), so that they may dip below 0
LOG_FRAC = 10  # a log table's values: -log2 of the degree in Q10 (ir: fuzzify, wide, table)
LOG_ZERO = 0xFFFF  # a log table's largest value: a degree of 2^-64 or less, 0 unscaled (>= 31 << LOG_FRAC)
# 2^30 * 2^(-k/64), k = 0 .. 64, rounded: the exp2 of a log table's fraction (ir: fuzzify, wide, table)
EXP2_Q30 = tuple(round(2.0 ** (30 - k / 64)) for k in range(65))
# -log2((64 + k) / 128) in Q10, k = 0 .. 64, rounded: a wide value's -log2 (ir: fuzzify, scaled, log_not)
LOG2_Q10 = tuple(round(-math.log2((64 + k) / 128) * 1024) for k in range(65))
COORD_BITS = 14
LINEAR_SHIFT = 14  # fraction bits of the coefficients of linear terms
RATIO_ONE = 1 << 16
SURFACE_FRAC_BITS = 12

# sampled outputs: the codes the backends switch on
# (2: min on a wide level; 3 and up: the other t-norms in Q15, see sampled)
SAMPLED_IMPLICATIONS = {"min": 0, "product": 1, "bounded_difference": 3, "drastic_product": 4,
                        "nilpotent_minimum": 5, "hamacher_product": 6, "einstein_product": 7}
# max folds per term (every t-norm is monotone: the strongest rule per term decides);
# the others fold rule by rule, as the reference engine does (a normalized sum of two is
# a bounded sum; 4 and up: the other s-norms in Q15, see sampled)
SAMPLED_AGGREGATIONS = {"max": 0, "sum": 1, "bounded_sum": 2, "probabilistic_sum": 3, "normalized_sum": 2,
                        "drastic_sum": 4, "einstein_sum": 5, "hamacher_sum": 6, "nilpotent_maximum": 7}
SAMPLED_DEFUZZIFIERS = {"centroid": 0, "bisector": 1, "mean_of_maxima": 2, "smallest_of_maxima": 3,
                        "largest_of_maxima": 4}
ENDS_CENTROID = 5  # the sampled defuzzifier code of a centroid on MATLAB's grid (sample_grid = "ends")


def sampled_defuzzifier(output: Output) -> int:
    """The code the backends read a sampled output's defuzzifier by (SAMPLED_DEFUZZIFIERS, or
    ENDS_CENTROID)."""
    return ENDS_CENTROID if output.sample_grid == "ends" else SAMPLED_DEFUZZIFIERS[output.defuzzify]

# the AND operators of the rules strategy (see strength): folded in Q15, exact or to a step
# (never thinner than half the smaller degree, or exactly a multiple of a step), and folded
# wide (Q30): a product, or an Einstein product (about half a product when both are small),
# of small degrees falls below one Q15 step
Q15_ANDS = ("min", "bounded_difference", "drastic_product", "nilpotent_minimum", "hamacher_product")
WIDE_ANDS = ("product", "einstein_product")
ORDERED_ANDS = ("hamacher_product", "einstein_product")  # rounded at each step: folded in rule order

# the hedges of a conclusion (see hedges) or a condition (see fuzzify): their codes, packed
# three bits each, innermost first, into a uint16 per rule and output or per hedged term
# (0: none), so at most five
HEDGE_CODES = {"very": 1, "extremely": 2, "somewhat": 3, "seldom": 4, "any": 5}
FIRES = 6  # last on the hedges of an output that reads Q15 (see hedges): at least 2^14 where w > 0
HEDGE_BITS = 3
MAX_HEDGES = 5

DONT_CARE = 0xFF  # literal: the rule does not test this input
# the operators of a rule's condition program (see strength, condition); its literals are below them
COND_NOT = 0xFFFF
COND_AND = 0xFFFE
COND_OR = 0xFFFD
NEGATED = 0x80  # literal flag: 'is not'
NO_TERM = 0xFF  # consequent: the rule does not set this output


@dataclass(frozen=True)
class Chain:
    """Fuzzifier of a strong partition: a segment table indexed by the shifted input."""

    shift: int
    cells: tuple[int, ...]  # uint8: segment of the first raw value of each cell
    starts: tuple[int, ...]  # uint16: first g of each segment
    bases: tuple[int, ...]  # uint16: position at the start of each segment
    slopes: tuple[int, ...]  # uint32: position per raw unit, Q16
    frac_bits: int
    # wide degrees (see fuzzify, wide): per segment the rising edge of its upper term, its
    # start (int32) and width (uint16, 0: the upper term is 0 there) in raw offsets times
    # 2^edge_shift; () where the degrees are Q15
    edge_shift: int = 0
    edge_starts: tuple[int, ...] = ()
    edge_widths: tuple[int, ...] = ()


@dataclass(frozen=True)
class Table:
    """Fuzzifier of any partition: the degrees of `width` consecutive terms from
    first[i] at the grid points g = i << shift, interpolated between points."""

    shift: int
    width: int
    first: tuple[int, ...]  # uint8 per grid point
    degrees: tuple[int, ...]  # uint16 Q15 plus TABLE_BIAS, `width` per grid point (log: -log2, Q10)
    # wide degrees (ir: fuzzify, wide, table): degrees holds -log2 of each degree in Q10
    # (LOG_ZERO for 0, no bias), interpolated as the Q15 ones and raised by EXP2_Q30 to Q30
    log: bool = False


@dataclass(frozen=True)
class Trapezoids:
    """Fuzzifier of triangles, trapezoids and rectangles in any arrangement: each
    term's corners (a, b, c, d) in raw offsets times 2^shift, its degree computed
    from them (ir: fuzzify, direct)."""

    shift: int
    corners: tuple[tuple[int, int, int, int], ...]


@dataclass(frozen=True)
class Input:
    name: str
    index: int
    raw_lo: int
    raw_hi: int
    step_num: int  # step = step_num / step_den (exported to C as integers)
    step_den: int
    unit: str | None
    terms: tuple[str, ...]
    chain: Chain | None  # rules strategy: a strong partition ...
    points: int  # surface strategy only: grid points along this input
    table: Table | None = None  # ... or any other partition
    trapezoids: Trapezoids | None = None  # ... or triangles and trapezoids overlapping freely
    # hedged terms, after the fuzzified ones in `terms`: per term (its base term's index,
    # the codes (HEDGE_CODES) of its hedges, innermost first; see fuzzify, hedged)
    hedged: tuple[tuple[int, tuple[int, ...]], ...] = ()
    # combined terms, after the hedged ones: per term the literals (term | NEGATED) of one
    # conjunction that tests this input more than once (see fuzzify, combined)
    combined: tuple[tuple[int, ...], ...] = ()
    # 'is not' of curved terms under wide degrees (see fuzzify, wide, not): per negated term
    # (its index, -log2(1 - degree) in Q10 at every raw offset g = 0 .. raw_hi - raw_lo, uint16,
    # LOG_ZERO where 1 - degree is 0 or below 2^-64)
    nots: tuple[tuple[int, tuple[int, ...]], ...] = ()

    @property
    def base_terms(self) -> int:
        """How many terms the fuzzifier computes (the hedged and combined ones follow them)."""
        return len(self.terms) - len(self.hedged) - len(self.combined)

    def first_slot(self, kind: str) -> int:
        """Where the terms of a kind start in `terms` (ir: fuzzify): the "base" ones (the
        fuzzifier's), then the "hedged", then the "combined"."""
        return {"base": 0, "hedged": self.base_terms, "combined": self.base_terms + len(self.hedged)}[kind]

    def term_kind(self, slot: int) -> tuple[str, int]:
        """The kind of the term in `slot` and its index among the terms of that kind."""
        kind = next(k for k in ("combined", "hedged", "base") if slot >= self.first_slot(k))
        return kind, slot - self.first_slot(kind)


@dataclass(frozen=True)
class Polynomial:
    """Area and moment of a clipped trapezoid as functions of its level (see module doc)."""

    g0: int
    g1: int
    p0: int
    p1: int
    p2: int


@dataclass(frozen=True)
class Overlap:
    """One piece of the minimum of some terms, a row of the centroid's inclusion-exclusion."""

    members: tuple[int, ...]  # term indices, ascending, two or more
    cap: int  # Q15: the top of the members' minimum
    start: int  # Q15: the height where this piece begins (0: its first)
    sign: int  # +1 (an odd number of members) or -1
    poly: Polynomial


@dataclass(frozen=True)
class Output:
    name: str
    index: int
    raw_lo: int
    raw_hi: int
    step_num: int
    step_den: int
    unit: str | None
    terms: tuple[str, ...]
    default_raw: int
    method: str  # "centroid", "singletons" or "weighted_sum" (rules strategy); "surface"
    polys: tuple[Polynomial, ...] = ()
    overlaps: tuple[Overlap, ...] = ()  # centroid
    positions: tuple[int, ...] = ()  # singletons: coordinate (Q14) of each term
    term_weights: tuple[int, ...] = ()  # singletons (centre of sums): each term's relative area, Q15
    weight_shift: int = 0  # singletons
    ratio_shift: int = 16
    linear: tuple[tuple[int, ...], ...] = ()  # linear terms: per term (A, B_1 .. B_n), see points
    # sampled (see the module doc): N points (midpoints, and the maxima's corners), each term's
    # non-zero degrees from its start
    samples: int = 0
    sample_limit: int = 0  # b[k] = a[k] >> s, s the smallest with (max a) >> s <= sample_limit
    sample_starts: tuple[int, ...] = ()
    sample_values: tuple[tuple[int, ...], ...] = ()
    sample_logs: bool = False  # sampled, log samples: sample_values are -log2 degrees (Q10), see sampled
    sample_positions: tuple[int, ...] = ()  # sampled maxima: each sample's point p[k], Q14, ascending
    sample_grid: str = "midpoints"  # sampled centroid: "midpoints", or "ends" (MATLAB's N points, lo .. hi)
    implication: str = "min"  # "min", "product"; "bounded_difference" (centre of sums); any t-norm (sampled, maxima)
    sample_aggregation: str = "max"  # "max" (per term), "sum", "bounded_sum", "probabilistic_sum" (per rule)
    defuzzify: str = "centroid"  # or bisector, mean_of_maxima, smallest_of_maxima, largest_of_maxima
    corners: tuple[tuple[int, int, int, int], ...] = ()  # maxima: each term's a, b, c, d in Q14 coordinates
    peaks: tuple[int, ...] = ()  # maxima of a t-norm other than min and product: each term's grid peak, Q15
    levels: str = "q15"  # its levels in Q15, "normalised" to a top near ONE, or kept "wide" (see levels;
    # on an output folded rule by rule: its rules' wide strengths lifted, see sampled and maxima, or as
    # they are under a probabilistic sum's maxima, see maxima, probabilistic)
    rule_shift: int = 0  # centroid of summed sets: each rule's area and moment >> rule_shift (see centroid)
    below_one: bool = False  # sampled: its polys' centre of sums where the strengths sum to <= 1 (see sampled)
    level_fold: str = "max"  # or "sum": how its terms' levels fold the rules' wide strengths (see levels)
    sum_shift: int = 0  # level_fold = sum: each wide strength is added shifted right by it
    why: str = ""  # why the lowering chose this method, for `compile --report`


@dataclass(frozen=True)
class Rule:
    literals: tuple[int, ...]  # per input: term index, DONT_CARE, or NEGATED | term
    consequents: tuple[int, ...]  # per output: term index or NO_TERM
    weight: int  # Q15
    line: int  # in the source, for reports
    order: tuple[int, ...] = ()  # the inputs the condition tests, in the order it names them
    or_next: bool = False  # an alternative OR-ed into the next row (see strength)
    # per output: the codes (HEDGE_CODES) of its conclusion's hedges, innermost first; () for
    # a rule with no hedged conclusion (see hedges)
    hedges: tuple[tuple[int, ...], ...] = ()
    # a condition that does not flatten into rows: its postfix program (see strength,
    # condition); () where the literals are the condition
    condition: tuple[int, ...] = ()


def condition_depth(rules) -> int:
    """The most values the rules' condition programs hold on the stack at once (0: none has one)."""
    deepest = 0
    for rule in rules:
        depth = 0
        for code in rule.condition:
            depth += 0 if code == COND_NOT else -1 if code in (COND_AND, COND_OR) else 1
            deepest = max(deepest, depth)
    return deepest


def folds_in_rule_order(and_op: str, rules) -> bool:
    """Whether the AND folds each rule's literals in the order its condition names them
    (a per-rule order table; see strength): an AND that rounds, and some condition that
    does not name its inputs in declaration order (else input order is that order)."""
    return and_op in ORDERED_ANDS and any(list(r.order) != sorted(r.order) for r in rules)


def packed(chain: tuple[int, ...]) -> int:
    """Hedge codes, innermost first, as the backends hold them: HEDGE_BITS each, the
    innermost in the lowest bits (0: none)."""
    return sum(code << (HEDGE_BITS * k) for k, code in enumerate(chain))


def packed_hedges(rule: Rule) -> tuple[int, ...]:
    """Per output, the rule's conclusion hedges packed (0: none)."""
    return tuple(packed(chain) for chain in rule.hedges or ((),) * len(rule.consequents))


def hedged(rules) -> bool:
    """Whether some rule hedges a conclusion (the backends then emit the hedge arithmetic)."""
    return any(r.hedges for r in rules)


def negated(rules) -> bool:
    """Whether some rule tests a term with 'is not' (a literal with NEGATED)."""
    return any(lit != DONT_CARE and lit & NEGATED for r in rules for lit in r.literals)


def concluding(rules, output: int) -> int:
    """How many of the rules set the output (the bound of what folds rule by rule into it)."""
    return sum(r.consequents[output] != NO_TERM for r in rules)


def bisector_sizes(outputs, rules) -> tuple[int, int]:
    """(trapezoids, kinks): the lengths of the exact bisectors' arrays (see maxima, bisector),
    the largest of any bisector output (1, 1 without one): a max bisector's terms and four
    corners a term; a summed one's concluding rules and their corners, at most four a rule and
    at most four a term plus two clip points a rule."""
    traps, kinks = [1], [1]
    for o in outputs:
        if o.method == "maxima" and o.defuzzify == "bisector":
            if o.sample_aggregation == "max":
                traps.append(len(o.terms))
                kinks.append(4 * len(o.terms))
            else:
                n = concluding(rules, o.index)
                traps.append(max(1, n))
                kinks.append(min(4 * len(o.terms) + 2 * n, 4 * max(1, n)))
    return max(traps), max(kinks)


@dataclass(frozen=True)
class Sizes:
    """What the generated code needs, as values: reported and exported as macros."""

    rom: int  # bytes of const tables
    ram: int  # bytes of automatic storage in one evaluation (no static state)
    tables: tuple[tuple[str, int], ...]  # (table, bytes), for the report


@dataclass(frozen=True)
class Stage:
    """One step of a composite controller, on int16 slots (see `Composite`).

    pass    targets[0] = sources[0]
    blend   k = clamp(sources[0], lo, hi);  w = ((k - lo) << 15) / (hi - lo)
            targets[0] = ASR(w * sources[1] + (ONE - w) * sources[2] + 2^14, 15)
    select  targets[0] = sources[1] if 2 * sources[0] >= lo + hi else sources[2]
    table   bilinear interpolation over a grid of sources[0] x sources[1], each
            clamped to its range, with the surface arithmetic; one grid per target
    params: blend and select (lo, hi); table (x_lo, x_hi, x_points, y_lo, y_hi, y_points)
    """

    kind: str
    sources: tuple[int, ...]
    targets: tuple[int, ...]
    params: tuple[int, ...]
    tables: tuple[tuple[int, ...], ...] = ()  # table: values per target, x varying slowest


@dataclass(frozen=True)
class Controller:
    name: str  # a valid C identifier: the prefix of every generated symbol
    source_path: str
    source_sha256: str
    strategy: str  # "rules" or "surface"
    and_op: str  # one of Q15_ANDS or WIDE_ANDS (rules strategy; any t-norm for the surface)
    inputs: tuple[Input, ...]
    outputs: tuple[Output, ...]
    rules: tuple[Rule, ...] = ()
    masks: tuple[tuple[tuple[int, ...], ...], ...] = ()  # [input][term] -> uint32 words
    idle: tuple[tuple[int, ...], ...] = ()  # [input] -> uint32 words: rules that need no term of it
    mask_words: int = 0
    surface: tuple[tuple[int, ...], ...] = ()  # [output] -> int16 values, input 0 varying slowest
    sizes: Sizes = Sizes(0, 0, ())
    why: str = ""  # surface strategy: why the rules strategy was not taken
    or_op: str = "max"  # the s-norm of the rows that have or_next (see strength)
    wide_degrees: bool = False  # the fuzzifiers give Q30 degrees (see fuzzify, wide; and = min or product)
    # the log tables' degrees are scaled by a common power of two at run time (see fuzzify, scaled)
    log_scaled: bool = False


@dataclass(frozen=True)
class Composite:
    """A controller: rule bases evaluated on its inputs, then stages on int16 slots.

    Slots: the clamped inputs first, then every part's outputs in order, then the
    controller's outputs in order.  C gets one entry point NAME_step; the parts
    keep their own files."""

    name: str
    source_path: str
    source_sha256: str
    inputs: tuple[Input, ...]
    outputs: tuple[Output, ...]
    parts: tuple[Controller, ...]
    part_inputs: tuple[tuple[int, ...], ...]  # per part: the slot of each of its inputs
    part_slots: tuple[int, ...]  # per part: the slot of its first output
    output_slot: int  # the slot of the first controller output
    stages: tuple[Stage, ...]
    sizes: Sizes = Sizes(0, 0, ())
    strategy: str = "composite"
