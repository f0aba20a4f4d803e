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
# Node.js is only needed for the glTF validator; Debian's nodejs/npm are installed only when no
# node/npm is on the PATH already.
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
	@if [ ! -f tools/node_modules/gltf-validator/package.json ] || [ ! -f tools/node_modules/playwright-core/package.json ]; then \
	  (cd tools && npm install --no-audit --no-fund --silent) || { echo "error: npm install in tools/ failed; the GLB validation tests and the studio browser test need it" >&2; exit 1; }; \
	fi
	@if [ ! -f web/studio/node_modules/three/package.json ] || [ ! -x web/studio/node_modules/.bin/esbuild ]; then \
	  (cd web/studio && npm install --no-audit --no-fund --silent) || echo "warning: npm install in web/studio/ failed; the studio page will not be built"; \
	fi
	@if [ ! -x web/node_modules/.bin/esbuild ] || [ ! -f web/node_modules/three/package.json ]; then \
	  (cd web && npm ci --no-audit --no-fund --silent) || echo "warning: npm ci in web/ failed; report.html will have no 3D view"; \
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
