//! Physically based facial animation (paper §2, after Zhang et al. 2003): mass–spring skin, muscles,
//! jaw and eyelids, expressions and animation scripts.
