# Writes a C++ file defining `const char <NAME>[]` (namespace real::tool::assets) with the bytes
# of the file IN and a terminating zero: cmake -DIN=file -DOUT=file.cpp -DNAME=kName -P this.
file(READ "${IN}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
file(WRITE "${OUT}.tmp" "// Generated from ${IN} by embed_asset.cmake; do not edit.\nnamespace real::tool::assets {\nextern const char ${NAME}[];\nconst char ${NAME}[] = {\n${bytes}'\\0'};\n}  // namespace real::tool::assets\n")
file(RENAME "${OUT}.tmp" "${OUT}")
