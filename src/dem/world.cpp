namespace grainlab::dem {}
