"""The embedded simulated phone: launcher, eight apps with typed state, renderer, XML, ground truth."""
