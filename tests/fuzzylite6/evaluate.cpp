// fuzzylite 6 (Debian's libfuzzylite-dev, C++) as an oracle: its own importers
// read FILE.fis (fuzzyc's .fis import, tests/test_fis.py), FILE.fcl or FILE.fll
// (fuzzyc's FCL and FLL export, tests/test_interop.py), by extension; every
// integral defuzzifier is set to RESOLUTION points, then the outputs are printed
// for each line of inputs on stdin.  `evaluate FILE --fcl` (`--fis`) prints instead
// the FCL (.fis) that fuzzylite 6's own FclExporter (FisExporter) writes for it
// (tests/test_interop.py).
// fuzzylite 6 compares floats within fuzzylite::macheps (1e-6 by default): a rule
// whose activation degree is at most 1e-6 does not fire, and a membership within
// 1e-6 of a corner snaps to it.  MATLAB has no such tolerance, so the harness sets
// it to 1e-14 (MACHEPS), to compare the import, not fuzzylite 6's rounding.
#include <fl/Headers.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: evaluate FILE.fis|FILE.fcl|FILE.fll RESOLUTION|--fcl|--fis < inputs\n");
        return 2;
    }
    fl::fuzzylite::setMachEps(1e-14);
    std::ifstream file(argv[1]);
    std::stringstream text;
    text << file.rdbuf();
    std::string path(argv[1]);
    std::string extension = path.size() > 4 ? path.substr(path.size() - 4) : "";
    fl::Engine* engine = extension == ".fcl" ? fl::FclImporter().fromString(text.str())
                         : extension == ".fll" ? fl::FllImporter().fromString(text.str())
                         : fl::FisImporter().fromString(text.str());
    if (std::string(argv[2]) == "--fcl" || std::string(argv[2]) == "--fis") {
        std::string written = std::string(argv[2]) == "--fcl" ? fl::FclExporter().toString(engine)
                                                               : fl::FisExporter().toString(engine);
        std::printf("%s\n", written.c_str());
        delete engine;
        return 0;
    }
    for (fl::OutputVariable* output : engine->outputVariables()) {
        if (fl::IntegralDefuzzifier* d = dynamic_cast<fl::IntegralDefuzzifier*>(output->getDefuzzifier())) {
            d->setResolution(std::atoi(argv[2]));
        }
    }
    std::string line;
    while (std::getline(std::cin, line)) {
        std::istringstream values(line);
        for (fl::InputVariable* input : engine->inputVariables()) {
            double value;
            values >> value;
            input->setValue(value);
        }
        engine->process();
        for (fl::OutputVariable* output : engine->outputVariables()) {
            std::printf("%.17g ", output->getValue());
        }
        std::printf("\n");
    }
    delete engine;
    return 0;
}
