# Copyright 2026 pm_joint_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

from glob import glob

from setuptools import find_packages, setup

package_name = 'pm_joint_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml') + ['config/fastdds.xml']),
        ('share/' + package_name + '/config/sweeps', glob('config/sweeps/*.yaml')),
        ('share/' + package_name + '/config/tune', glob('config/tune/*.yaml')),
        ('share/' + package_name + '/config/identification',
         glob('config/identification/*.yaml')),
    ],
    install_requires=['setuptools', 'numpy', 'PyYAML', 'matplotlib', 'scipy', 'threadpoolctl',
                      'rosbags', 'dask', 'distributed', 'optuna', 'cmaes'],
    zip_safe=True,
    maintainer='pm_joint_ros developers',
    maintainer_email='pm-joint-ros@example.org',
    description='SIL simulation and adaptive NN control of a pneumatic-muscle joint',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'plant = pm_joint_ros.plant:main',
            'controller = pm_joint_ros.controller:main',
            'sil = pm_joint_ros.sil:main',
            'study = pm_joint_ros.study:main',
            'sweep = pm_joint_ros.sweep:main',
            'bench = pm_joint_ros.bench:main',
            'record = pm_joint_ros.record:main',
            'plot = pm_joint_ros.plot:main',
            'tune = pm_joint_ros.tune:main',
            'identify = pm_joint_ros.identify:main',
        ],
    },
)
