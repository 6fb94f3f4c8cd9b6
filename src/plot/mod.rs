//! Figures: the paper's Fig. 4 as a stacked SVG or PNG.
