// Carrier for a shared precompiled header (cmake/pf_pch.cmake); holds no code.
