"""UI types: accessibility elements, hierarchy parsing and the mobile_use action space."""
