"""Task components: commands, sections, start states and events, chosen by `conf/task/*.yaml`."""
