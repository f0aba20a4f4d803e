# garmentgen — convenience targets around CMake. `make demo` and `make test` are the two set-up
# commands on a fresh Debian 12 machine.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
GG_WERROR ?= OFF
CMAKE_FLAGS ?=
DEB_PACKAGES := cmake g++ make pkg-config libeigen3-dev libsuitesparse-dev libnanoflann-dev \
  libtbb-dev libopencv-dev libtinyobjloader-dev libtinygltf-dev libcli11-dev nlohmann-json3-dev \
  libfmt-dev libspdlog-dev libstb-dev libgtest-dev libgmock-dev libbenchmark-dev libpng-dev libjpeg62-turbo-dev \
  clang libclang-rt-14-dev libcpp-httplib-dev chromium libcsv-dev slurm-wlm munge libcgal-dev libzip-dev \
  zlib1g-dev blender python3-numpy libtorch-dev
# Node.js builds the web bundles and runs the glTF validator and the browser test; Debian's
# nodejs/npm are installed only when no node/npm is on the PATH already.
NODE_PACKAGES := $(if $(shell command -v node 2>/dev/null),,nodejs) $(if $(shell command -v npm 2>/dev/null),,npm)

.PHONY: all deps build test demo bench fuzz format clean

all: build

deps:
	@missing=$$(for p in $(DEB_PACKAGES) $(NODE_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing: $$missing"; \
	  SUDO=$$( [ "$$(id -u)" -eq 0 ] || echo sudo ); \
	  $$SUDO apt-get update -q && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -q $$missing; \
	fi
	@# One npm set-up (package.json at the root): three.js + esbuild for the web bundles, gltf-validator
	@# and playwright-core for the tests. Reinstalled when the lock file is newer than the install.
	@if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ] || \
	   [ ! -x node_modules/.bin/esbuild ]; then \
	  npm ci --no-audit --no-fund --silent || { echo "error: npm ci failed; the web viewer, the studio page and the tests that validate GLB files or drive the browser need it" >&2; exit 1; }; \
	fi

$(BUILD_DIR)/CMakeCache.txt:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DGG_WERROR=$(GG_WERROR) $(CMAKE_FLAGS)

build: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

demo: build
	bash tools/demo.sh $(BUILD_DIR)/bin/garmentgen demo-out

bench: build
	@for b in $(BUILD_DIR)/bin/bench_*; do echo "== $$b"; $$b --benchmark_min_time=0.2 || exit 1; done

fuzz:
	cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DGG_BUILD_FUZZ=ON -DGG_BUILD_TESTS=OFF -DGG_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
	cmake --build build-fuzz -j $(JOBS) --target fuzz_obj fuzz_ply fuzz_gltf
	bash fuzz/run.sh build-fuzz/bin 60

format:
	clang-format -i $$(git ls-files '*.cpp' '*.h')

clean:
	rm -rf $(BUILD_DIR) build-fuzz demo-out
