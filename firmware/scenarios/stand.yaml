# Stand still for 10 s: the standing controller holds the nominal pose (../shared/DESIGN.md §4).
name: stand
duration_s: 10
