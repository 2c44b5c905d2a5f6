#!/usr/bin/env bash
# Install everything stepmap needs on Debian 12 (bookworm): compilers, Vulkan (loader, headers,
# Mesa's lavapipe CPU driver, validation layers), glslang, GLFW, GLM, tinygltf, OpenImageIO,
# nlohmann-json, CLI11, meshoptimizer, GoogleTest, Dear ImGui, Eigen (the fluence reference's solver), Xvfb, pytest, Pillow and
# NumPy for the Python tests; libllvm19 for Mitsuba's fast CPU backend (the path-traced references). Safe to run again; skips what is installed.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools glslang-tools spirv-tools
  libglfw3-dev libglm-dev libtinygltf-dev nlohmann-json3-dev libcli11-dev libopenimageio-dev libmeshoptimizer-dev
  libgtest-dev googletest libimgui-dev libstb-dev libeigen3-dev
  xvfb xauth
  clang libclang-rt-14-dev
  python3 python3-venv python3-numpy python3-pil python3-pytest
  libllvm19
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
sudo_cmd=""
[ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo_cmd apt-get update -q
$sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
